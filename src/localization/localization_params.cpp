#include "ceiling_lamp_nav/localization/localization_params.h"

namespace ceiling_lamp_nav
{

namespace
{
using C = LocalizationNodeParams;

ParamSpec rosOnly(ParamSpec s)
{
  s.ros_only = true;
  return s;
}

const ParamRange kNonNegative = ParamRange::atLeast(0.0);
const ParamRange kPositive = ParamRange::above(0.0);
const ParamRange kProbability = ParamRange::open(0.5, 1.0);

void addNode(ParamTable<C>& t)
{
  t.section("Map, start and frames")
      .add(rosOnly(paramSpec("map_file", "path", "the topological map (maps/*.yaml); an invalid map: the nodelet refuses to start")),
           [](C& c) -> std::string& { return c.map_file; })
      .add(rosOnly(paramSpec("start_node", "node id", "the robot starts at this node's pose; the node must have a yaw")),
           [](C& c) -> std::string& { return c.start_node; });
  ParamSpec start_pose = rosOnly(paramSpec("start_pose", "m, m, rad", "start here instead of at start_node (experiments off the graph's nodes)"));
  start_pose.optional = true;
  start_pose.list_size = 3;
  t.add(start_pose, [](C& c) -> std::vector<double>& { return c.start_pose; });
  ParamSpec mode = paramSpec("mode", "", "filter: EKF fusing odometry and lamps; reset: the paper, odometry reset to the lamp pose");
  mode.choices = { "filter", "reset" };
  t.addChoice(mode, [](const C& c) { return std::string(toString(c.filter.mode)); },
              [](C& c, const std::string& s) { parseCorrectionMode(s, &c.filter.mode); });
  t.add(rosOnly(paramSpec("map_frame", "frame", "fixed frame of the map")), [](C& c) -> std::string& { return c.map_frame; })
      .add(rosOnly(paramSpec("odom_frame", "frame", "odometry frame")), [](C& c) -> std::string& { return c.odom_frame; })
      .add(rosOnly(paramSpec("base_frame", "frame", "robot frame")), [](C& c) -> std::string& { return c.base_frame; });
  ParamSpec source = rosOnly(paramSpec("odom_source", "", "topic: nav_msgs/Odometry on `odom`; tf: odom_frame -> base_frame looked up at each image stamp"));
  source.choices = { "topic", "tf" };
  t.add(source, [](C& c) -> std::string& { return c.odom_source; })
      .add(rosOnly(paramSpec("transform_tolerance", "s", "map->odom is stamped image time + this (as amcl), so it stays valid until the next image", kNonNegative)),
           [](C& c) -> double& { return c.transform_tolerance; })
      .add(rosOnly(paramSpec("publish_tf", "bool", "publish map -> odom")), [](C& c) -> bool& { return c.publish_tf; })
      .add(rosOnly(paramSpec("node_radius", "m", "graph_position names a node when the robot is within this of it", kPositive)),
           [](C& c) -> double& { return c.node_radius; })
      .add(rosOnly(paramSpec("markers_min_period", "s", "localization/markers is republished at most this often (when the observed set changes)", kNonNegative)),
           [](C& c) -> double& { return c.markers_min_period; })
      .add(paramSpec("odom_wait", "s", "an image the odometry does not cover yet waits at most this long (steady wall time: messages in transit) for the odometry at its stamp, then uses it extrapolated or the newest", kNonNegative),
           [](C& c) -> double& { return c.front_end.odom_wait; })
      .add(paramSpec("initial_sigma_xy", "m", "1-sigma of the start pose, and floor of an initialpose's covariance", kNonNegative),
           [](C& c) -> double& { return c.front_end.initial_sigma_xy; })
      .add(paramSpec("initial_sigma_yaw", "rad", "same for yaw", kNonNegative), [](C& c) -> double& { return c.front_end.initial_sigma_yaw; })
      .add(paramSpec("global_localization", "bool", "start with no pose at all and localize globally from the ceiling (start_node and start_pose are then ignored)"),
           [](C& c) -> bool& { return c.front_end.start_global; });
}

void addInputFaults(ParamTable<C>& t)
{
  t.section("Input faults: broken messages, time going backwards, odometry jumps (doc/reliability.md)")
      .add(rosOnly(paramSpec("max_lamps", "", "a vision/lamps message with more entries than this is dropped whole (counted; the image is used for prediction only)", ParamRange::atLeast(1.0))),
           [](C& c) -> int& { return c.max_lamps; })
      .add(rosOnly(paramSpec("time_jump_back", "s", "a lamps or odom stamp, or the ROS clock, this much older than the newest seen: time went backwards (bag looped); buffers cleared, re-initialised at the start pose (or globally)", kPositive)),
           [](C& c) -> double& { return c.time_jump_back; })
      .add(rosOnly(paramSpec("odom_max_speed", "m/s", "an odom step faster than this (and longer than odom_jump_min) is a jump, not motion: the odometry continues from its last pose", kPositive)),
           [](C& c) -> double& { return c.odom_max_speed; })
      .add(rosOnly(paramSpec("odom_max_turn_rate", "rad/s", "same for rotation", kPositive)),
           [](C& c) -> double& { return c.odom_max_turn_rate; })
      .add(rosOnly(paramSpec("odom_jump_min", "m, rad", "odom steps shorter than this (and turns smaller) are never jumps", kPositive)),
           [](C& c) -> double& { return c.odom_jump_min; })
      .add(rosOnly(paramSpec("odom_stall", "s", "no odom for this long (wall time) while images come: a stall, logged and counted (images then use the newest odometry, see odom_wait)", kPositive)),
           [](C& c) -> double& { return c.odom_stall; });
}

void addGlobal(ParamTable<C>& t)
{
  t.section("Global localization: pose hypotheses over the whole map (unknown start, kidnap)")
      .add(paramSpec("global_on_lost", "bool", "entering LOST (lamps contradict the prediction: carried, slipped, wrong start) starts a global localization"),
           [](C& c) -> bool& { return c.filter.global.on_lost; })
      .add(paramSpec("global_gate_probability", "1", "chi-square quantile for a hypothesis to explain a lamp", kProbability),
           [](C& c) -> double& { return c.filter.global.gate_probability; })
      .add(paramSpec("global_process_inflation", "1", "factor on the odometry noise variance for the hypotheses (their odometry errors are not known yet)", ParamRange::atLeast(1.0)),
           [](C& c) -> double& { return c.filter.global.process_inflation; })
      .add(paramSpec("global_miss_penalty", "log likelihood", "per image and map lamp a hypothesis puts well inside the image that nothing was seen of", kNonNegative),
           [](C& c) -> double& { return c.filter.global.miss_penalty; })
      .add(paramSpec("global_clutter_penalty", "log likelihood", "per image and whole lamp of a map lamp's shape a hypothesis cannot explain", kNonNegative),
           [](C& c) -> double& { return c.filter.global.clutter_penalty; })
      .add(paramSpec("global_prune_margin", "log likelihood", "hypotheses this far below the best are dropped", kPositive),
           [](C& c) -> double& { return c.filter.global.prune_margin; })
      .add(paramSpec("global_commit_margin", "log likelihood", "the best hypothesis must lead the runner-up by this to be committed", kPositive),
           [](C& c) -> double& { return c.filter.global.commit_margin; })
      .add(paramSpec("global_commit_min_lamps", "count", "distinct map lamps the winner must have matched", ParamRange::atLeast(1)),
           [](C& c) -> int& { return c.filter.global.commit_min_lamps; })
      .add(paramSpec("global_max_hypotheses", "count", "at most this many hypotheses (the worst are dropped)", ParamRange::atLeast(1)),
           [](C& c) -> int& { return c.filter.global.max_hypotheses; })
      .add(paramSpec("global_miss_margin", "1", "fraction of the image size a lamp must be inside to count as missed", ParamRange::atLeast(0.0)),
           [](C& c) -> double& { return c.filter.global.miss_margin; })
      .add(paramSpec("global_reseed_images", "count", "images with lamps that no hypothesis explains before the search starts again", ParamRange::atLeast(1)),
           [](C& c) -> int& { return c.filter.global.reseed_images; });
}

void addPrediction(ParamTable<C>& t)
{
  t.section("Prediction: wheel odometry with variance growing linearly with motion")
      .add(paramSpec("odom_sigma_along_per_sqrt_m", "m/sqrt(m)", "position noise along the direction of travel", kNonNegative),
           [](C& c) -> double& { return c.filter.odom_sigma_along_per_sqrt_m; })
      .add(paramSpec("odom_sigma_cross_per_sqrt_m", "m/sqrt(m)", "position noise across it (side slip; the heading error adds the rest)", kNonNegative),
           [](C& c) -> double& { return c.filter.odom_sigma_cross_per_sqrt_m; })
      .add(paramSpec("odom_sigma_yaw_per_sqrt_m", "rad/sqrt(m)", "heading noise per distance driven", kNonNegative),
           [](C& c) -> double& { return c.filter.odom_sigma_yaw_per_sqrt_m; })
      .add(paramSpec("odom_sigma_yaw_per_sqrt_rad", "rad/sqrt(rad)", "heading noise per rotation", kNonNegative),
           [](C& c) -> double& { return c.filter.odom_sigma_yaw_per_sqrt_rad; })
      .add(paramSpec("odom_sigma_xy_per_sqrt_s", "m/sqrt(s)", "creep while standing still (0 = none)", kNonNegative),
           [](C& c) -> double& { return c.filter.odom_sigma_xy_per_sqrt_s; })
      .add(paramSpec("odom_max_extrapolation", "s", "an image up to this much newer than the odometry uses it extrapolated at constant velocity", kNonNegative),
           [](C& c) -> double& { return c.filter.odom_max_extrapolation; })
      .add(paramSpec("history", "s", "odometry kept to pair late images with the odometry at their stamp", kPositive),
           [](C& c) -> double& { return c.filter.history; });
  t.section("Systematic odometry errors, estimated in the state")
      .add(paramSpec("estimate_odometry_bias", "bool", "false: pose-only filter"), [](C& c) -> bool& { return c.filter.estimate_odometry_bias; })
      .add(paramSpec("bias_yaw_per_m_sigma", "rad/m", "prior 1-sigma of the heading drift per metre (wheel radius mismatch)", kNonNegative),
           [](C& c) -> double& { return c.filter.bias_yaw_per_m_sigma; })
      .add(paramSpec("bias_scale_sigma", "1", "prior 1-sigma of the distance scale error (wheel radius)", kNonNegative),
           [](C& c) -> double& { return c.filter.bias_scale_sigma; })
      .add(paramSpec("bias_rot_scale_sigma", "1", "prior 1-sigma of the rotation scale error (wheel base)", kNonNegative),
           [](C& c) -> double& { return c.filter.bias_rot_scale_sigma; })
      .add(paramSpec("bias_yaw_per_m_walk", "rad/m/sqrt(m)", "random walk of the drift per metre driven", kNonNegative),
           [](C& c) -> double& { return c.filter.bias_yaw_per_m_walk; })
      .add(paramSpec("bias_scale_walk", "1/sqrt(m)", "random walk of the scale error per metre", kNonNegative),
           [](C& c) -> double& { return c.filter.bias_scale_walk; })
      .add(paramSpec("bias_rot_scale_walk", "1/sqrt(rad)", "random walk of the rotation scale per radian turned", kNonNegative),
           [](C& c) -> double& { return c.filter.bias_rot_scale_walk; });
  t.section("Noise that adapts to the innovations (covariance matching, bounded)")
      .add(paramSpec("adapt_window", "images", "forgetting window of the innovation statistics the process and measurement noise scales are estimated from (0 = off)", kNonNegative),
           [](C& c) -> double& { return c.filter.adapt_window; })
      .add(paramSpec("adapt_lamp_window", "lamps", "forgetting window of the process noise scale, estimated from the innovations of lamps associated afresh", ParamRange::atLeast(1.0)),
           [](C& c) -> double& { return c.filter.adapt_lamp_window; })
      .add(paramSpec("adapt_max_process_scale", "1", "largest factor on the odometry process noise variance", ParamRange::atLeast(1.0)),
           [](C& c) -> double& { return c.filter.adapt_max_process_scale; })
      .add(paramSpec("adapt_max_noise_scale", "1", "largest factor on the lamp measurement variance", ParamRange::atLeast(1.0)),
           [](C& c) -> double& { return c.filter.adapt_max_noise_scale; })
      .add(paramSpec("gate_retry_inflation", "1", "every usable lamp of an image failed the gate, a whole one among them: association is retried once with the predicted pose covariance times this (1 = no retry)", ParamRange::atLeast(1.0)),
           [](C& c) -> double& { return c.filter.gate_retry_inflation; });
}

void addMeasurement(ParamTable<C>& t)
{
  t.section("Measurement noise (lamp -> base_link through the camera intrinsics and tf extrinsics)")
      .add(paramSpec("default_pixel_sigma", "px", "lamp-centre 1-sigma when the detector gives no sigma_u/sigma_v", kPositive),
           [](C& c) -> double& { return c.filter.noise.default_pixel_sigma; })
      .add(paramSpec("default_theta_sigma", "rad", "axis 1-sigma when the detector gives no sigma_theta", kPositive),
           [](C& c) -> double& { return c.filter.noise.default_theta_sigma; })
      .add(paramSpec("min_pixel_sigma", "px", "floor on the detector's sigma_u/sigma_v", kNonNegative),
           [](C& c) -> double& { return c.filter.noise.min_pixel_sigma; })
      .add(paramSpec("min_theta_sigma", "rad", "floor on the detector's sigma_theta", kNonNegative),
           [](C& c) -> double& { return c.filter.noise.min_theta_sigma; })
      .add(paramSpec("bias_pixel_sigma", "px", "1-sigma of the part of the lamp-centre error that persists while a lamp is tracked (vignetting, halo, lens residuals; used with bias_states)", kNonNegative),
           [](C& c) -> double& { return c.filter.noise.bias_pixel_sigma; })
      .add(paramSpec("bias_theta_sigma", "rad", "the same for the lamp axis", kNonNegative),
           [](C& c) -> double& { return c.filter.noise.bias_theta_sigma; })
      .add(paramSpec("height_sigma", "m", "uncertainty of the lamp plane height above the camera", kNonNegative),
           [](C& c) -> double& { return c.filter.noise.height_sigma; })
      .add(paramSpec("tilt_sigma", "rad", "uncertainty of the camera mounting angles", kNonNegative),
           [](C& c) -> double& { return c.filter.noise.tilt_sigma; })
      .add(paramSpec("lamp_position_sigma", "m", "uncertainty of a map lamp's centre", kNonNegative),
           [](C& c) -> double& { return c.filter.noise.lamp_position_sigma; })
      .add(paramSpec("lamp_yaw_sigma", "rad", "uncertainty of a map lamp's yaw", kNonNegative),
           [](C& c) -> double& { return c.filter.noise.lamp_yaw_sigma; })
      .add(paramSpec("recovered_sigma_scale", "1", "sigma multiplier for a partial lamp completed from its known shape", kPositive),
           [](C& c) -> double& { return c.filter.noise.recovered_sigma_scale; })
      .add(paramSpec("partial_sigma_scale", "1", "sigma multiplier for a partial lamp not completed (only with use_partial_unrecovered)", kPositive),
           [](C& c) -> double& { return c.filter.noise.partial_sigma_scale; })
      .add(paramSpec("reliability_floor", "1", "variance is divided by max(reliability, this) (reliability 0 = not given: no scaling)", kPositive),
           [](C& c) -> double& { return c.filter.noise.min_reliability; });
}

void addAssociation(ParamTable<C>& t)
{
  t.section("Data association")
      .add(paramSpec("gate_probability", "1", "Mahalanobis gate as chi-square quantile (3 dof with axis, 2 without)", kProbability),
           [](C& c) -> double& { return c.filter.association.gate_probability; })
      .add(paramSpec("reacquire_gate_probability", "1", "wider gate while LOST (still only unambiguous matches)", kProbability),
           [](C& c) -> double& { return c.filter.association.reacquire_gate_probability; })
      .add(paramSpec("candidate_radius", "m", "map lamps within this (+ 3 sigma) of the lamp's predicted place are candidates", kPositive),
           [](C& c) -> double& { return c.filter.association.candidate_radius; })
      .add(paramSpec("shape_tolerance", "1", "a full lamp's length and width (px) must match the map lamp's within this fraction ...", kNonNegative),
           [](C& c) -> double& { return c.filter.association.shape_tolerance; })
      .add(paramSpec("shape_tolerance_px", "px", "... plus this (small images): skylights and exit signs are rejected", kNonNegative),
           [](C& c) -> double& { return c.filter.association.shape_tolerance_px; })
      .add(paramSpec("min_axis_ratio", "1", "map lamps with length/width below this give no orientation measurement", kNonNegative),
           [](C& c) -> double& { return c.filter.association.min_axis_ratio; })
      .add(paramSpec("track_timeout", "s", "a tracker track's label is forgotten after this long unseen", kPositive),
           [](C& c) -> double& { return c.filter.association.track_timeout; })
      .add(paramSpec("id_border_margin", "1", "a partial lamp names its map lamp only when completed with its centre this far (fraction of the image width) inside the image", kNonNegative),
           [](C& c) -> double& { return c.filter.association.id_border_margin; })
      .add(paramSpec("use_partial_unrecovered", "bool", "let partial lamps the detector did not complete correct the pose (paper: no)"),
           [](C& c) -> bool& { return c.filter.use_partial_unrecovered; })
      .add(paramSpec("min_reliability", "1", "lamps less reliable than this (and > 0) are labelled but not used", kNonNegative),
           [](C& c) -> double& { return c.filter.min_reliability; })
      .add(paramSpec("iterations", "count", "iterated-EKF iterations (1 = plain EKF)", ParamRange::closed(1, 20)),
           [](C& c) -> int& { return c.filter.iterations; })
      .add(paramSpec("correlation_window", "tracks", "forgetting window of the lamp variance factor learnt from the innovations of lamp tracks (errors persisting over a track; 0 = off)", kNonNegative),
           [](C& c) -> double& { return c.filter.correlation_window; })
      .add(paramSpec("correlation_max_scale", "1", "largest factor on the lamp variance for errors correlated along a track (with bias_states: on the bias covariance)", ParamRange::atLeast(1.0)),
           [](C& c) -> double& { return c.filter.correlation_max_scale; })
      .add(paramSpec("bias_states", "count", "lamps whose persisting measurement error (bias_pixel_sigma, bias_theta_sigma) is a filter state while they are tracked (0 = off: every image's error counts as independent)", ParamRange::closed(0, 32)),
           [](C& c) -> int& { return c.filter.bias_states; })
      .add(paramSpec("bias_length", "1", "correlation length of that error as the lamp moves in the image, as a fraction of the image width", kPositive),
           [](C& c) -> double& { return c.filter.bias_length; })
      .add(paramSpec("bias_timeout", "s", "a lamp unseen this long loses its bias state", kPositive),
           [](C& c) -> double& { return c.filter.bias_timeout; })
      .add(paramSpec("bias_min_scale", "1", "smallest factor the innovations of lamps associated afresh may scale the bias covariance by (the largest is correlation_max_scale)", kPositive),
           [](C& c) -> double& { return c.filter.bias_min_scale; })
      .add(paramSpec("error_budget", "bool", "publish the error budget's covariance: the error the filter's gains leave, per noise source (odometry, lamp bias, lamp white noise), each source's size fitted to the lamps' innovations (needs bias_states)"),
           [](C& c) -> bool& { return c.filter.error_budget; })
      .add(paramSpec("budget_window", "lamps", "forgetting window of the error budget's fit of the noise sizes", ParamRange::atLeast(1.0)),
           [](C& c) -> double& { return c.filter.budget.window; })
      .add(paramSpec("budget_prior_weight", "lamps", "the fit is ridged toward the configured noise sizes by this many lamps' worth", kNonNegative),
           [](C& c) -> double& { return c.filter.budget.prior_weight; })
      .add(paramSpec("budget_min_scale", "1", "smallest fitted factor on a noise source's configured variance", kPositive),
           [](C& c) -> double& { return c.filter.budget.min_scale; })
      .add(paramSpec("budget_max_scale", "1", "largest fitted factor on a noise source's configured variance", kPositive),
           [](C& c) -> double& { return c.filter.budget.max_scale; })
      .add(paramSpec("budget_min_lamps", "lamps", "lamps of evidence before the error budget's covariance is published (the filter's until then)", kNonNegative),
           [](C& c) -> double& { return c.filter.budget.min_lamps; })
      .add(paramSpec("pose_floor_sigma_xy", "m", "the posterior position 1-sigma is kept at least this: the lamp map's own error is the same at every sighting (0 = none)", kNonNegative),
           [](C& c) -> double& { return c.filter.pose_floor_sigma_xy; })
      .add(paramSpec("pose_floor_sigma_yaw", "rad", "the same for yaw", kNonNegative), [](C& c) -> double& { return c.filter.pose_floor_sigma_yaw; })
      .add(paramSpec("reset_reliability", "1", "reset mode: reset only with a lamp at least this reliable (0 = not given counts as 1)", kNonNegative),
           [](C& c) -> double& { return c.filter.reset_reliability; });
}

void addHealth(ParamTable<C>& t)
{
  t.section("Health: OK / DEGRADED / LOST")
      .add(paramSpec("image_margin", "1", "a map lamp is expected in view when its predicted centre is this fraction inside the image", ParamRange::halfOpen(0.0, 0.5)),
           [](C& c) -> double& { return c.filter.image_margin; })
      .add(paramSpec("degraded_distance", "m", "driven with lamps expected in view and none matched -> DEGRADED", kPositive),
           [](C& c) -> double& { return c.filter.health.degraded_distance; })
      .add(paramSpec("lost_distance", "m", "same -> LOST", kPositive), [](C& c) -> double& { return c.filter.health.lost_distance; })
      .add(paramSpec("degraded_gate_failures", "count", "consecutive images whose usable lamps all fail the gate -> DEGRADED (a single failure changes nothing)", ParamRange::atLeast(2)),
           [](C& c) -> int& { return c.filter.health.degraded_gate_failures; })
      .add(paramSpec("lost_gate_failures", "count", "same -> LOST (innovations too large); at least degraded_gate_failures", ParamRange::atLeast(1)),
           [](C& c) -> int& { return c.filter.health.lost_gate_failures; })
      .add(paramSpec("gate_min_offset", "m", "a lamp that failed the gate contradicts the pose only this far from the nearest map lamp (less: the covariance is too small, the pose is not wrong)", kNonNegative),
           [](C& c) -> double& { return c.filter.health.gate_min_offset; })
      .add(paramSpec("degraded_sigma", "m", "position 1-sigma (largest axis) above this -> DEGRADED", kPositive),
           [](C& c) -> double& { return c.filter.health.degraded_sigma; })
      .add(paramSpec("recover_sigma", "m", "DEGRADED -> OK needs the position 1-sigma below this (hysteresis; at most degraded_sigma)", kPositive),
           [](C& c) -> double& { return c.filter.health.recover_sigma; })
      .add(paramSpec("lost_sigma", "m", "above this -> LOST", kPositive), [](C& c) -> double& { return c.filter.health.lost_sigma; })
      .add(paramSpec("recover_images", "count", "DEGRADED -> OK needs lamps matched in this many consecutive images", ParamRange::atLeast(1)),
           [](C& c) -> int& { return c.filter.health.recover_images; })
      .add(paramSpec("min_dwell", "s", "a state is held at least this long before it may improve (worsening is immediate)", kNonNegative),
           [](C& c) -> double& { return c.filter.health.min_dwell; })
      .add(paramSpec("lost_inflate_sigma_xy", "m", "entering LOST, the position sigma is raised to at least this", kNonNegative),
           [](C& c) -> double& { return c.filter.lost_inflate_sigma_xy; })
      .add(paramSpec("lost_inflate_sigma_yaw", "rad", "and the yaw sigma to at least this", kNonNegative),
           [](C& c) -> double& { return c.filter.lost_inflate_sigma_yaw; });
}

ParamTable<C> makeTable()
{
  ParamTable<C> t;
  addNode(t);
  addInputFaults(t);
  addPrediction(t);
  addMeasurement(t);
  addAssociation(t);
  addHealth(t);
  addGlobal(t);
  t.check([](const C& c, std::vector<ParamProblem>& out) {
    if (c.filter.association.reacquire_gate_probability < c.filter.association.gate_probability)
      out.push_back({ "reacquire_gate_probability", "must not be below gate_probability (" +
                                                        formatParamValue(c.filter.association.gate_probability) + ")" });
    if (c.filter.health.recover_sigma > c.filter.health.degraded_sigma)
      out.push_back({ "recover_sigma", "must not be above degraded_sigma (" + formatParamValue(c.filter.health.degraded_sigma) + ")" });
    if (c.filter.health.lost_sigma < c.filter.health.degraded_sigma)
      out.push_back({ "lost_sigma", "must not be below degraded_sigma (" + formatParamValue(c.filter.health.degraded_sigma) + ")" });
    if (c.filter.health.lost_distance < c.filter.health.degraded_distance)
      out.push_back({ "lost_distance", "must not be below degraded_distance (" + formatParamValue(c.filter.health.degraded_distance) + ")" });
    if (c.filter.budget.min_scale > c.filter.budget.max_scale)
      out.push_back({ "budget_min_scale", "must not be above budget_max_scale (" +
                                              formatParamValue(c.filter.budget.max_scale) + ")" });
    if (c.filter.global.prune_margin < c.filter.global.commit_margin)
      out.push_back({ "global_prune_margin", "must not be below global_commit_margin (" +
                                                 formatParamValue(c.filter.global.commit_margin) + ")" });
    if (c.filter.health.lost_gate_failures < c.filter.health.degraded_gate_failures)
      out.push_back({ "lost_gate_failures", "must be >= degraded_gate_failures (" +
                                                std::to_string(c.filter.health.degraded_gate_failures) + ")" });
  });
  return t;
}
}  // namespace

const ParamTable<LocalizationNodeParams>& localizationParamTable()
{
  static const ParamTable<LocalizationNodeParams> table = makeTable();
  return table;
}

LocalizationNodeParams loadLocalizationParams(const std::string& path, YamlProblems& problems)
{
  return localizationParamTable().loadFile(path, problems);
}

std::vector<std::string> LampLocalizer::validate(const LocalizerParams& p)
{
  LocalizationNodeParams c;
  c.filter = p;
  std::vector<std::string> out;
  for (const ParamProblem& e : localizationParamTable().validate(c))
    out.push_back(e.text());
  return out;
}

}  // namespace ceiling_lamp_nav
