// The quasi-static elastic catenary (Irvine, "Cable Structures", 1981; docs/MODEL.md §Elastic
// catenary): a uniform cable of unstretched length l, axial stiffness EA and weight w per
// unstretched length, hanging under gravity between the platform anchor B and the frame anchor A.
//
// In the plane of the cable, origin at B, x horizontal toward A and z up (against gravity), A is
// at (x_A, z_A) with x_A >= 0. The unknowns are H >= 0, the constant horizontal force, and V, the
// vertical component of the force the cable exerts on the platform at B: the cable pulls B with
// (H, V), and at unstretched arc length s from B the force along the cable is (H, V + w s). The
// tensions are t_B = sqrt(H^2 + V^2) and t_A = sqrt(H^2 + (V + w l)^2), and the endpoint map is
//   x(l) = H l / EA + (H / w) [asinh((V + w l) / H) - asinh(V / H)]
//   z(l) = (V l + w l^2 / 2) / EA + (t_A - t_B) / w,
// evaluated without cancellation for small w l / H and exactly for w = 0 (the straight elastic
// cable). Everything here is allocation-free and never throws; failures are statuses.
#pragma once

#include <limits>

#include "cdpr/model/types.hpp"

namespace cdpr {

struct CatenaryParams {
  double EA_N = std::numeric_limits<double>::infinity();  ///< > 0; +infinity: inextensible
  double weight_N_per_m = 0.0;                            ///< >= 0, per unstretched metre
};

/// One cable's solution and the warm start of its next solve. A solve starts from (H_N, V_N,
/// l_m) when `valid` (falling back to a cold start if that fails) and leaves its solution here.
struct CatenaryState {
  double H_N = 0.0;  ///< horizontal force (>= 0)
  double V_N = 0.0;  ///< vertical force on the platform at B (> 0: the cable pulls B up)
  double l_m = 0.0;  ///< unstretched length (an output of solve_catenary_for_tension)
  bool valid = false;
  int iterations = 0;  ///< Newton iterations of the last solve (both attempts)
};

enum class CatenaryStatus {
  Ok,            ///< the endpoint is reproduced to the tolerance (kCatenaryTolerance)
  NoSolution,    ///< no equilibrium: an inextensible cable not longer than its chord (shorter,
                 ///< if weightless), or, given t_A, a vertical cable that t_A cannot hold up
  NotConverged,  ///< kCatenaryMaxIterations reached or the line search failed (given t_A, also
                 ///< where t_A is below what any length of the cable needs: no solution)
  InvalidInput,  ///< a non-finite or out-of-range argument; nothing was solved
};
const char* to_string(CatenaryStatus status);

/// Residual tolerance, relative to (chord + 1 m), and the Newton iteration limit of a solve (a
/// warm start gets 10 of them, the cold start the rest). solve_catenary adds kCatenaryRounding * l,
/// the endpoint map's own rounding, which matters only for a cable thousands of times longer than
/// its chord.
inline constexpr double kCatenaryTolerance = 1e-12;
inline constexpr double kCatenaryRounding = 4e-15;
inline constexpr int kCatenaryMaxIterations = 30;

/// The endpoint map at (H, V, l) and its analytic partial derivatives.
struct CatenaryEndpoint {
  double x_m = 0.0, z_m = 0.0;
  double dx_dH = 0.0, dx_dV = 0.0, dz_dH = 0.0, dz_dV = 0.0;  ///< m/N; dx_dV == dz_dH
  double dx_dl = 0.0, dz_dl = 0.0;  ///< at fixed (H, V): the stretched tangent at A
  double t_A_N = 0.0, t_B_N = 0.0;
};
/// Requires H >= 0, l >= 0, EA > 0, w >= 0. At H = 0 the cable is vertical (x = 0); dx_dH is
/// +infinity there if the cable has a low point between the ends (V < 0 < V + w l). With w = 0 and
/// H = V = 0 (no force on a weightless cable) the direction is undefined: x = z = 0 and the
/// derivatives are 0.
CatenaryEndpoint catenary_endpoint(double H_N, double V_N, double l_m,
                                   const CatenaryParams& params);

/// Solves (x, z)(H, V) = (x_A, z_A) at the unstretched length l > 0: Newton with a line search
/// that minimises the cable's convex complementary energy along the step (the residual is its
/// gradient), from `state` when it is valid, else (or if that fails) from a cold start (the
/// inextensible catenary of the elastically stretched length, a scalar equation). A near-vertical
/// cable (x_A within the tolerance of 0) is solved in closed form with H = 0. A weightless cable is
/// straight: t = EA (chord - l) / l along the chord, and no force if l >= chord (slack). On success
/// `state` holds the solution (valid, l_m = l); otherwise it is invalid with H = V = 0.
CatenaryStatus solve_catenary(double x_A_m, double z_A_m, double l_m, const CatenaryParams& params,
                              CatenaryState& state);

/// The same cable given the tension t_A >= 0 at the A end (what a winch at A holds) instead of
/// its length: unknowns H, V and l, with t_A kept exact by writing (H, V + w l) = t_A (cos phi,
/// sin phi). Newton on (phi, l) from `state` (H, V, l_m) when it is valid, else from the taut
/// straight-cable estimate, so a cold start finds the short (taut) branch where a long (slack) one
/// also holds t_A. On success l_m = state.l_m. A vertical cable is solved in closed form: hanging
/// straight down from A to B if A is above B (NoSolution if t_A cannot hold that), straight down
/// from B to A if A is below.
CatenaryStatus solve_catenary_for_tension(double x_A_m, double z_A_m, double t_A_N,
                                          const CatenaryParams& params, CatenaryState& state,
                                          double& l_m);

/// A cable between the world points B (platform) and A (frame) under gravity along -up.
struct CatenaryForces {
  Vec3 force_on_platform_N = Vec3::Zero();  ///< H e_h + V up = -t_B s_B
  Vec3 force_on_frame_N = Vec3::Zero();     ///< -(H e_h + (V + w l) up) = t_A s_A
  Vec3 s_A = Vec3::Zero();  ///< unit tangent at A, from A into the cable (the straight s_i)
  Vec3 s_B = Vec3::Zero();  ///< unit tangent at B, pointing out of the cable (away from A)
  double t_A_N = 0.0, t_B_N = 0.0;
  double l_m = 0.0;  ///< unstretched length
};

/// solve_catenary in the plane of B, A and `up` (unit to 1e-6, = -g / |g|): x_A is the length
/// of the horizontal part of A - B, z_A = (A - B) . up, and e_h the horizontal unit vector from B
/// toward A. When x_A is within the tolerance of 0, H = 0 and e_h is not needed: the cable is a
/// vertical straight elastic bar carrying its weight. A slack tangent (t = 0) is the chord's
/// direction. Anything but Ok leaves `out` zero, with l_m set.
CatenaryStatus catenary_forces(const Vec3& B, const Vec3& A, const Vec3& up, double l_m,
                               const CatenaryParams& params, CatenaryState& state,
                               CatenaryForces& out);
/// The same given the tension at A (solve_catenary_for_tension); out.l_m is the length found.
CatenaryStatus catenary_forces_for_tension(const Vec3& B, const Vec3& A, const Vec3& up,
                                           double t_A_N, const CatenaryParams& params,
                                           CatenaryState& state, CatenaryForces& out);

}  // namespace cdpr
