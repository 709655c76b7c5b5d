#pragma once
//! @file map_markers.h
//! @brief rviz markers of the topological map (contract: latched `localization/markers`):
//! lamp rectangles at their height, observed lamps highlighted, graph nodes by type, edges and
//! labels.
//!
//! Stable namespaces and ids (id = index in the map's vectors), so republishing with another
//! highlight set replaces the markers in place:
//! | ns            | type                 | id          |
//! |---------------|----------------------|-------------|
//! | `lamps`       | CUBE (flat)          | lamp index  |
//! | `lamp_labels` | TEXT_VIEW_FACING     | lamp index  |
//! | `nodes`       | SPHERE               | node index  |
//! | `node_yaws`   | ARROW (nodes with yaw)| node index |
//! | `node_labels` | TEXT_VIEW_FACING     | node index  |
//! | `edges`       | LINE_LIST            | 0           |
//! | `edge_lamps`  | LINE_LIST (lamp to its edges, optional) | 0 |

#include "ceiling_lamp_nav/map/topological_map.h"

#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include <set>
#include <string>

namespace ceiling_lamp_nav
{

struct MapMarkerOptions
{
  std::string frame_id;        //!< empty: the map's frame_id
  ros::Time stamp;             //!< zero (default): rviz uses the latest transform
  double lamp_thickness = 0.03;  //!< height of the lamp boxes (m)
  double node_diameter = 0.35;   //!< (m)
  double node_z = 0.1;           //!< height of the node spheres and edges (m); the floor is z=0
  double edge_width = 0.05;      //!< (m)
  double text_height = 0.25;     //!< (m)
  bool labels = true;            //!< lamp and node labels
  bool lamp_edge_links = false;  //!< thin lines from each lamp down to the edges it belongs to
  //! @brief Put a DELETEALL marker first: use when the map itself changed, so markers of lamps
  //! or nodes that no longer exist vanish. It clears every namespace of the rviz display.
  bool delete_all_first = false;
};

//! @brief Builds the marker array; lamps whose id is in `highlighted` (observed or identified
//! lamps) are drawn bright green instead of yellow-white.
visualization_msgs::MarkerArray buildMapMarkers(const TopologicalMap& map,
                                                const std::set<std::string>& highlighted = {},
                                                const MapMarkerOptions& options = MapMarkerOptions());

//! @brief RGBA of a node type in the marker array (also for a legend).
std_msgs::ColorRGBA nodeTypeColour(NodeType t);

}  // namespace ceiling_lamp_nav
