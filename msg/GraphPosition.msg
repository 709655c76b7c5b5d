# Where the robot is on the topological map.
std_msgs/Header header
string node        # node the robot is at (empty when between nodes)
string edge_from   # edge the robot is on
string edge_to
float64 progress   # metres travelled from edge_from along the edge
