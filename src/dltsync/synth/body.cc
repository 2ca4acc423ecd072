#include "dltsync/synth/body.h"

#include <cmath>

namespace dltsync {

const std::array<const char*, kNumLandmarks> kLandmarkNames = {
    "l_wrist", "r_wrist", "l_elbow", "r_elbow", "l_shoulder", "r_shoulder", "l_hip", "r_hip",
    "l_knee",  "r_knee",  "l_ankle", "r_ankle", "l_toe",      "r_toe",      "head"};

namespace {

constexpr double kTrunk = 0.50, kHead = 0.25, kUpperArm = 0.30, kForearm = 0.27;
constexpr double kThigh = 0.43, kShank = 0.42, kFoot = 0.15;
constexpr double kPi = 3.14159265358979323846;

// Direction at angle a in the x-z plane, measured from +z towards +x.
Eigen::Vector3d Dir(double a) { return {std::sin(a), 0.0, std::cos(a)}; }

double Smooth(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// Sagittal joint state: absolute segment angles (from +z towards +x).
struct Posture {
  Eigen::Vector3d hip_centre;
  double trunk = 0;            // hip -> shoulder
  double arm[2] = {kPi, kPi};  // shoulder -> elbow, left and right
  double elbow_flex[2] = {0, 0};
  double thigh[2] = {kPi, kPi};  // hip -> knee
  double knee_flex[2] = {0, 0};  // shank = thigh + knee_flex
};

std::array<LandmarkPose, kNumLandmarks> Build(const Posture& p) {
  std::array<LandmarkPose, kNumLandmarks> out;
  const double side_y[2] = {+1.0, -1.0};  // left, right
  const Eigen::Vector3d shoulder_c = p.hip_centre + kTrunk * Dir(p.trunk);
  const auto set = [&](int index, const Eigen::Vector3d& position, double segment_angle) {
    // The plate turns with its segment about the lateral axis: its up
    // direction is the segment's, its right direction perpendicular in x-z.
    out[index].position = position;
    out[index].plate_y = Dir(segment_angle);
    out[index].plate_x = Dir(segment_angle + kPi / 2);
  };
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector3d lateral(0, side_y[s], 0);
    const Eigen::Vector3d shoulder = shoulder_c + 0.18 * lateral;
    const Eigen::Vector3d elbow = shoulder + kUpperArm * Dir(p.arm[s]) + 0.02 * lateral;
    const Eigen::Vector3d wrist = elbow + kForearm * Dir(p.arm[s] + p.elbow_flex[s]);
    const Eigen::Vector3d hip = p.hip_centre + 0.10 * lateral;
    const Eigen::Vector3d knee = hip + kThigh * Dir(p.thigh[s]);
    const double shank = p.thigh[s] + p.knee_flex[s];
    const Eigen::Vector3d ankle = knee + kShank * Dir(shank);
    const Eigen::Vector3d toe = ankle + kFoot * Dir(shank - kPi / 2);
    set(0 + s, wrist, p.arm[s] + p.elbow_flex[s] + kPi);
    set(2 + s, elbow, p.arm[s] + kPi);
    set(4 + s, shoulder, p.trunk);
    set(6 + s, hip, p.trunk);
    set(8 + s, knee, p.thigh[s] + kPi);
    set(10 + s, ankle, shank + kPi);
    set(12 + s, toe, shank + kPi);
  }
  set(14, shoulder_c + kHead * Dir(p.trunk), p.trunk);
  return out;
}

// Giant circles: hands on the bar, the straight body circling it, faster
// through the bottom, with the hips piking and arching.
Posture GiantCircle(double t) {
  const double w = 2 * kPi / 1.7;
  const double phi = kPi + w * t + 0.35 * std::sin(w * t);  // bar -> feet direction
  Posture p;
  const Eigen::Vector3d bar(0, 0, 2.8);
  const Eigen::Vector3d shoulder_c = bar + (kForearm + kUpperArm) * Dir(phi);
  p.hip_centre = shoulder_c + kTrunk * Dir(phi);
  p.trunk = phi + kPi;
  p.arm[0] = p.arm[1] = phi + kPi;
  const double hip = 0.3 * std::sin(2 * w * t + 0.5) + 0.1 * std::sin(0.7 * t);
  p.thigh[0] = phi + hip;
  p.thigh[1] = phi + hip + 0.04;
  p.knee_flex[0] = p.knee_flex[1] = 0.05;
  return p;
}

// Rings: straps swing with a growing amplitude; the body swings further than
// the straps and whips at the hips.
Posture Rings(double t, double duration_s) {
  const double period = 2.0;
  const double amplitude = 0.45 + 0.35 * t / std::max(duration_s, 1e-9);
  const double psi = amplitude * std::sin(2 * kPi * t / period);
  const Eigen::Vector3d pivot(0, 0, 5.8);
  const Eigen::Vector3d rings = pivot + 2.5 * Dir(kPi + psi);
  const double phi = kPi + 1.4 * psi;
  Posture p;
  const Eigen::Vector3d shoulder_c = rings + (kForearm + kUpperArm) * Dir(phi);
  p.hip_centre = shoulder_c + kTrunk * Dir(phi);
  p.trunk = phi + kPi;
  p.arm[0] = p.arm[1] = phi + kPi;
  const double whip = -0.5 * std::cos(2 * kPi * t / period) * amplitude;
  p.thigh[0] = p.thigh[1] = phi + whip;
  p.knee_flex[0] = p.knee_flex[1] = 0.05;
  return p;
}

// Phases of a movement meet smoothly: over 2 * half_s around a boundary the
// posture moves from one phase's to the next's (angles and position blended),
// so that no joint jumps between frames, as none does in a real body.
Posture Blend(const Posture& a, const Posture& b, double w) {
  Posture p;
  const auto mix = [w](double x, double y) { return (1 - w) * x + w * y; };
  p.hip_centre = (1 - w) * a.hip_centre + w * b.hip_centre;
  p.trunk = mix(a.trunk, b.trunk);
  for (int s = 0; s < 2; ++s) {
    p.arm[s] = mix(a.arm[s], b.arm[s]);
    p.elbow_flex[s] = mix(a.elbow_flex[s], b.elbow_flex[s]);
    p.thigh[s] = mix(a.thigh[s], b.thigh[s]);
    p.knee_flex[s] = mix(a.knee_flex[s], b.knee_flex[s]);
  }
  return p;
}

template <typename Before, typename After>
Posture Across(double t, double boundary, double half_s, Before before, After after) {
  if (t <= boundary - half_s) return before(t);
  if (t >= boundary + half_s) return after(t);
  return Blend(before(t), after(t), Smooth((t - (boundary - half_s)) / (2 * half_s)));
}

// Vault: a run-up at 7.5 m/s, take-off at 1.1 s, a flight of one straight
// somersault (0.85 s), a landing that settles into a stand.
constexpr double kVaultTakeOff = 1.1, kVaultFlight = 0.85;
constexpr double kTumbleTakeOff = 0.8, kTumbleFlight = 0.72;

Posture Vault(double t) {
  constexpr double kTakeOff = kVaultTakeOff, kFlight = kVaultFlight;
  const double x0 = -7.0 + 7.5 * kTakeOff;
  const auto run = [](double time) {
    Posture p;
    const double stride = 2 * kPi * 1.6 * time;
    p.hip_centre = Eigen::Vector3d(-7.0 + 7.5 * time, 0, 0.95 + 0.04 * std::sin(2 * stride));
    p.trunk = 0.15;
    for (int s = 0; s < 2; ++s) {
      const double phase = s ? kPi : 0.0;
      p.thigh[s] = kPi + 0.55 * std::sin(stride + phase);
      p.knee_flex[s] = -0.6 * (1 + std::sin(stride + phase + 1.2));
      p.arm[s] = kPi - 0.7 * std::sin(stride + phase);
      p.elbow_flex[s] = -1.3;
    }
    return p;
  };
  const auto flight = [x0](double time) {
    Posture p;
    const double tau = std::clamp(time - kVaultTakeOff, -0.2, kVaultFlight);
    p.hip_centre = Eigen::Vector3d(x0 + 4.5 * tau, 0, 0.95 + 4.17 * tau - 4.905 * tau * tau);
    p.trunk = 0.15 + 2 * kPi * Smooth(tau / kFlight);
    for (int s = 0; s < 2; ++s) {
      p.arm[s] = p.trunk;  // overhead
      p.thigh[s] = p.trunk + kPi + 0.1 * std::sin(3 * tau + s);
    }
    return p;
  };
  const auto landed = [x0](double time) {
    Posture p;
    const double after = std::max(0.0, time - kTakeOff - kFlight);
    p.hip_centre = Eigen::Vector3d(x0 + 4.5 * kFlight + 0.3 * (1 - std::exp(-4 * after)), 0, 0.95);
    p.trunk = 2 * kPi + 0.15 * std::exp(-4 * after);
    for (int s = 0; s < 2; ++s) {
      p.arm[s] = p.trunk + kPi - 2.6;
      p.thigh[s] = 3 * kPi;
    }
    return p;
  };
  return Across(t, kTakeOff, 0.08, run,
                [&](double time) { return Across(time, kTakeOff + kFlight, 0.08, flight, landed); });
}

// Tumble: an arm swing and knee bend, a tucked back somersault (take-off at
// 0.8 s, 0.72 s of flight), a landing that straightens with the arms up.
Posture Tumble(double t) {
  constexpr double kTakeOff = kTumbleTakeOff, kFlight = kTumbleFlight;
  const auto prepare = [](double time) {
    Posture p;
    const double prep = Smooth(time / kTakeOff);
    p.hip_centre = Eigen::Vector3d(0, 0, 0.95 - 0.2 * std::sin(kPi * prep));
    p.trunk = 0.3 * std::sin(kPi * prep);
    for (int s = 0; s < 2; ++s) {
      p.arm[s] = kPi - 0.3 * prep - 1.2 * std::sin(kPi * prep) + 0.02 * s;  // back, then forward and up
      p.thigh[s] = kPi - 0.6 * std::sin(kPi * prep);
      p.knee_flex[s] = 1.2 * std::sin(kPi * prep);
    }
    return p;
  };
  const auto flight = [](double time) {
    Posture p;
    const double tau = std::clamp(time - kTumbleTakeOff, 0.0, kTumbleFlight);
    const double tuck = std::sin(kPi * tau / kFlight);
    p.hip_centre = Eigen::Vector3d(-1.3 * tau, 0, 0.95 + 3.53 * tau - 4.905 * tau * tau);
    p.trunk = -2 * kPi * Smooth(tau / kFlight);
    for (int s = 0; s < 2; ++s) {
      p.arm[s] = p.trunk + kPi - 0.3 - 1.5 * tuck + 0.02 * s;
      p.thigh[s] = p.trunk + kPi - 2.1 * tuck - 0.03 * s;
      p.knee_flex[s] = 2.2 * tuck;
    }
    return p;
  };
  const auto landed = [](double time) {
    Posture p;
    const double after = std::max(0.0, time - kTakeOff - kFlight);
    p.hip_centre = Eigen::Vector3d(-1.3 * kFlight, 0, 0.95 - 0.1 * std::sin(kPi * std::min(after / 0.6, 1.0)));
    p.trunk = -2 * kPi;
    for (int s = 0; s < 2; ++s) {
      p.arm[s] = p.trunk + kPi - 0.3 - 2.6 * Smooth(after / 0.5) + 0.02 * s;
      p.thigh[s] = p.trunk + kPi - 0.03 * s;
      p.knee_flex[s] = 0.3 * std::sin(kPi * std::min(after / 0.6, 1.0));
    }
    return p;
  };
  return Across(t, kTakeOff, 0.06, prepare,
                [&](double time) { return Across(time, kTakeOff + kFlight, 0.06, flight, landed); });
}

}  // namespace

std::array<LandmarkPose, kNumLandmarks> BodyAt(SynthScene::Movement movement, double t, double duration_s) {
  switch (movement) {
    case SynthScene::Movement::kVault:
      return Build(Vault(t));
    case SynthScene::Movement::kTumble:
      return Build(Tumble(t));
    case SynthScene::Movement::kRings:
      return Build(Rings(t, duration_s));
    case SynthScene::Movement::kGiantCircle:
      break;
  }
  return Build(GiantCircle(t));
}

}  // namespace dltsync
