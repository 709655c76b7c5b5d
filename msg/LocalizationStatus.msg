uint8 OK=0
uint8 DEGRADED=1
uint8 LOST=2
std_msgs/Header header
uint8 state
string last_lamp          # id of the last lamp used for a correction
float64 since_last_lamp   # seconds since that correction
string reason             # why the state is what it is (empty when OK)
