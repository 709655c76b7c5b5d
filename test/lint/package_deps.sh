#!/bin/bash
# package.xml lists exactly the ROS packages CMakeLists.txt finds (CLN_CATKIN_COMPONENTS): no
# dependency declared and unused, none used and undeclared. Prints the differences.
root="${1:-$(dirname "$0")/../..}"
cmake_list=$(sed -n '/^set(CLN_CATKIN_COMPONENTS/,/)/p' "$root/CMakeLists.txt" | tr ' ()' '\n\n\n' |
  grep -E '^[a-z0-9_]+$' | grep -v '^set$' | sort -u)
system="visp libopencv-dev eigen yaml-cpp"
xml_list=$(grep -oE '<depend>[^<]+</depend>' "$root/package.xml" | sed 's#</\?depend>##g' | sort -u)
missing=$(comm -23 <(echo "$cmake_list") <(echo "$xml_list"))
extra=$(comm -13 <(echo "$cmake_list") <(echo "$xml_list") | grep -vxF -f <(echo "$system" | tr ' ' '\n'))
status=0
[ -n "$missing" ] && { echo "package_deps: found in CMakeLists.txt but not a <depend> of package.xml: $missing"; status=1; }
[ -n "$extra" ] && { echo "package_deps: <depend> in package.xml but not found in CMakeLists.txt: $extra"; status=1; }
[ $status -eq 0 ] && echo "package_deps: $(echo "$cmake_list" | wc -l) ROS packages, package.xml and CMakeLists.txt agree"
exit $status
