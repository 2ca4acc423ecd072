// Where a DLT puts its camera, and whether two cameras can triangulate.
//
// With P = [M | p4] the DLT's 3x4 projection matrix (dlt_types.h), the
// camera's centre is C = -M^-1 p4 (the point P maps to nothing), and its
// principal axis is the third row of M, signed by det(M) so that it points
// the way the camera looks. Two cameras triangulate a point X as well as
// the angle between C_a - X and C_b - X allows: a depth error grows as
// 1 / sin(angle), and at 0 (one camera twice, or two on one spot) the rays
// coincide. Units: object units, degrees.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "dltsync/core/dlt_types.h"

namespace dltsync {

// Below this angle at the scene, two cameras are said not to triangulate.
constexpr double kMinTriangulationAngleDeg = 2.0;

// nullopt when M is singular (not a camera: a DLT of a degenerate fit).
std::optional<Eigen::Vector3d> CameraCentre(const Dlt& dlt);
Eigen::Vector3d PrincipalAxis(const Dlt& dlt);  // unit length

// The angle the two centres make at `at`, degrees (0 when they coincide).
double TriangulationAngleDeg(const Eigen::Vector3d& centre_a, const Eigen::Vector3d& centre_b,
                             const Eigen::Vector3d& at);

// The point nearest every camera's principal axis (least squares): where the
// cameras look together. nullopt when the axes are (nearly) parallel.
std::optional<Eigen::Vector3d> WhereTheCamerasLook(const std::vector<Dlt>& dlts);

// False with a sentence naming the pair and the reason when some pair of
// cameras cannot triangulate at `scene` (the control points' centroid, or
// where the cameras look; with neither, only coinciding centres are
// caught), or a DLT is not a camera. names[c] names camera c.
bool CheckTriangulation(const std::vector<Dlt>& dlts, const std::vector<std::string>& names,
                        const std::optional<Eigen::Vector3d>& scene, std::string* why);

}  // namespace dltsync
