// check_map MAP.yaml...: validates map files (see ceiling_lamp_nav/map/check_map.h). No ROS needed.

#include "ceiling_lamp_nav/map/check_map.h"

#include <iostream>

int main(int argc, char** argv)
{
  return ceiling_lamp_nav::checkMapMain(argc, argv, std::cout, std::cerr);
}
