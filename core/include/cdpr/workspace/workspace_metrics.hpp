// Per-pose workspace metrics (docs/MODEL.md §Workspace metrics): capacity margin, tension factor,
// condition number of W, cable-length limits and interference, beside the wrench feasibility of
// evaluate_pose (cdpr/workspace/workspace.hpp). All allocation-free.
//
// Force and moment units: the capacity margin and the condition number work on the scaled
// structure matrix S W, S = diag(1, 1, 1, 1/L, 1/L, 1/L), so a moment M counts as the force M / L
// at the lever arm L (the characteristic length, by default the platform's half size: a moment
// is then the force pair at the platform's edge that makes it). Both are in N.
#pragma once

#include "cdpr/kinematics/kinematics.hpp"
#include "cdpr/model/robot_model.hpp"
#include "cdpr/model/types.hpp"
#include "cdpr/workspace/interference.hpp"
#include "cdpr/workspace/workspace.hpp"

namespace cdpr {

/// Capacity margin (Guay, Cardou, Cruz-Ruiz, Caro 2014, by the hyperplane-shifting method of
/// Bouchard, Gosselin, Moore 2010): the available wrench set {S W t : lo <= t <= hi} is a
/// zonotope whose facets lie on hyperplanes spanned by 5 columns of S W; the margin is the
/// minimum, over those facets and the vertices of the scaled required set S (nominal + box), of
/// the signed distance from the vertex to the facet's hyperplane (N; > 0 inside). Inside it is
/// the radius of the largest ball about the required set within the available set; outside it
/// is minus the largest distance beyond a facet hyperplane (a lower bound of the distance).
/// Exact: every C(m, 5) subset is tried. -infinity if rank W < 6. `normal` (optional) gets the
/// unit normal (scaled coordinates) of the limiting facet, pointing out of the set.
double capacity_margin(const Mat6M& W, const TensionBounds& bounds, const WrenchSet& required,
                       double characteristic_length_m, Vec6* normal = nullptr);

/// Tension factor (Pham, Yeo, Yang, Chen 2009): max over positive null vectors t of W of
/// min_i t_i / max_i t_i, in [0, 1]; 0 without wrench closure. It is the best-balanced null
/// vector, not the ratio of a particular tension distribution: exact from the slack
/// sigma = tension_slack(W, 0, [0, 1]) as sigma / (1 - sigma) (a t in [sigma, 1 - sigma] has the
/// ratio sigma / (1 - sigma), and a ratio rho scales into [rho / (1 + rho), 1 / (1 + rho)]).
double tension_factor(const Mat6M& W);

/// sigma_max / sigma_min of S W (infinity if rank-deficient).
double condition_number(const Mat6M& W, double characteristic_length_m);

/// Interference options for the workspace tools: the platform as the convex hull of its anchors
/// (hull_interference_options, docs/MODEL.md §Interference), as in the simulator.
InterferenceOptions workspace_interference_options(const RobotModel& robot);

/// Feasibility by the capacity margin's sign: the required set within the available one (the
/// verdict of evaluate_pose, up to rounding at the boundary, at about 1/700 of its cost: no
/// tension LP) and every cable length within its limits. `margin` (optional) gets the capacity
/// margin (N). Runs the inverse kinematics into kd.
bool feasible_by_capacity(const RobotModel& robot, const Pose& pose,
                          const Vec6& disturbance_half_range, double characteristic_length_m,
                          KinematicsData& kd, double* margin = nullptr);

/// Every metric at `pose` (uses kd as scratch); `capability` gets evaluate_pose's verdict.
/// `interference`: e.g. workspace_interference_options(robot).
PoseMetrics evaluate_pose_metrics(const RobotModel& robot, const Pose& pose,
                                  const Vec6& disturbance_half_range,
                                  const InterferenceOptions& interference,
                                  const MetricOptions& options, KinematicsData& kd,
                                  PoseCapability& capability);

/// The characteristic length options resolve to for `robot` (m).
double characteristic_length(const RobotModel& robot, const MetricOptions& options);

}  // namespace cdpr
