#include "ceiling_lamp_nav/ros/param_reader.h"

namespace ceiling_lamp_nav
{

std::optional<ParamValue> paramValueFromXmlRpc(const XmlRpc::XmlRpcValue& v)
{
  XmlRpc::XmlRpcValue x = v;  // the accessors are not const
  switch (x.getType())
  {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return ParamValue(static_cast<bool>(x));
    case XmlRpc::XmlRpcValue::TypeInt:
      return ParamValue(static_cast<long long>(static_cast<int>(x)));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return ParamValue(static_cast<double>(x));
    case XmlRpc::XmlRpcValue::TypeString:
      return ParamValue(static_cast<std::string>(x));
    case XmlRpc::XmlRpcValue::TypeArray:
    {
      std::vector<double> out;
      for (int i = 0; i < x.size(); ++i)
      {
        if (x[i].getType() == XmlRpc::XmlRpcValue::TypeDouble)
          out.push_back(static_cast<double>(x[i]));
        else if (x[i].getType() == XmlRpc::XmlRpcValue::TypeInt)
          out.push_back(static_cast<int>(x[i]));
        else
          return std::nullopt;
      }
      return ParamValue(out);
    }
    default:
      return std::nullopt;
  }
}

}  // namespace ceiling_lamp_nav
