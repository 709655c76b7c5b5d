// print_params [--package-dir DIR]: writes doc/parameters.md (every parameter of the localization,
// vision and navigation nodelets, from their parameter tables, with the values of DIR/config/*.yaml) on
// standard output. No ROS needed. Exit status: 0 done, 1 a shipped config is invalid, 2 usage.
#include "ceiling_lamp_nav/eval/parameter_docs.h"

#include <cstring>
#include <exception>
#include <iostream>
#include <string>

int main(int argc, char** argv)
{
  std::string dir = ".";
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--package-dir" && i + 1 < argc)
      dir = argv[++i];
    else if (a == "-h" || a == "--help")
    {
      std::cout << "usage: print_params [--package-dir DIR] > doc/parameters.md\n"
                   "Prints the parameter documentation of the localization, vision and navigation nodelets\n"
                   "(navigator and base controller) as Markdown, with the values DIR/config/localization.yaml,\n"
                   "DIR/config/vision.yaml and DIR/config/navigation.yaml set (DIR: .).\n";
      return 0;
    }
    else
    {
      std::cerr << "print_params: unknown argument '" << a << "' (see --help)\n";
      return 2;
    }
  }
  try
  {
    std::cout << ceiling_lamp_nav::parameterDocumentation(dir);
  }
  catch (const std::exception& e)
  {
    std::cerr << "print_params: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
