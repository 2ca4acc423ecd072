#include "dltsync/synth/scene.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <type_traits>

#include "dltsync/synth/body.h"

namespace dltsync {

Eigen::Matrix3d SynthCamera::CamFromWorldRotation() const {
  const Eigen::Vector3d z = (look_at - position).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();  // looking straight up or down
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = z.transpose();
  return r;
}

Dlt SynthCamera::TrueDlt() const {
  const Eigen::Matrix3d r = CamFromWorldRotation();
  Eigen::Matrix3d k;
  k << focal_px, 0, principal_point.x(), 0, focal_px, principal_point.y(), 0, 0, 1;
  Eigen::Matrix<double, 3, 4> rt;
  rt << r, -r * position;
  Eigen::Matrix<double, 3, 4> p = k * rt;
  p /= p(2, 3);
  Dlt dlt;
  for (int i = 0; i < 11; ++i) dlt.L[i] = p(i / 4, i % 4);
  return dlt;
}

bool SynthCamera::Project(const Eigen::Vector3d& point_in_world, Eigen::Vector2d* uv) const {
  const Eigen::Vector3d p = CamFromWorldRotation() * (point_in_world - position);
  if (p.z() <= 1e-6) return false;
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double r2 = x * x + y * y;
  const double d = 1.0 + k1 * r2 + k2 * r2 * r2;
  *uv = Eigen::Vector2d(focal_px * x * d + principal_point.x(), focal_px * y * d + principal_point.y());
  return true;
}

Eigen::Vector2d SynthCamera::Undistort(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d xd = (uv - principal_point) / focal_px;
  if (k1 == 0.0 && k2 == 0.0) return xd;
  // Solve x (1 + k1 r^2 + k2 r^4) = xd along the ray: radial, so one unknown.
  const double rd = xd.norm();
  if (rd == 0.0) return xd;
  double r = rd;
  for (int it = 0; it < 20; ++it) {
    const double r2 = r * r;
    const double f = r * (1 + k1 * r2 + k2 * r2 * r2) - rd;
    const double df = 1 + 3 * k1 * r2 + 5 * k2 * r2 * r2;
    const double step = f / df;
    r -= step;
    if (std::abs(step) < 1e-15) break;
  }
  return xd * (r / rd);
}

const char* ToString(SynthScene::Movement m) {
  switch (m) {
    case SynthScene::Movement::kVault:
      return "vault";
    case SynthScene::Movement::kTumble:
      return "tumble";
    case SynthScene::Movement::kGiantCircle:
      return "giant_circle";
    case SynthScene::Movement::kRings:
      return "rings";
  }
  return "giant_circle";
}

namespace {

// A frame of poles as in a gym: 4 poles in front and 4 behind, 3 plates each,
// over 6.5 x 2 x 2.2 m, every plate facing the cameras' side (-y).
std::vector<ObjectTag> PoleFrame() {
  std::vector<ObjectTag> tags;
  int id = 0;
  for (int row = 0; row < 2; ++row)
    for (int pole = 0; pole < 4; ++pole)
      for (int level = 0; level < 3; ++level) {
        const double x = -3.0 + 2.0 * pole + 0.9 * row;
        const double y = row == 0 ? -1.0 : 1.0;
        const double z = 0.4 + 1.1 * level + 0.25 * row;
        tags.push_back({"tag" + std::to_string(id), id, {x, y, z}, {0, -1, 0}});
        ++id;
      }
  return tags;
}

// A 0.6 m lab cube: 3 plates on each of its two faces towards the cameras,
// and 4 on poles at its top corners.
std::vector<ObjectTag> LabCube() {
  std::vector<ObjectTag> tags;
  const std::vector<Eigen::Vector3d> centres = {
      {-0.2, -0.3, 0.15}, {0.2, -0.3, 0.3},  {-0.1, -0.3, 0.5}, {0.3, -0.3, 0.55}, {-0.3, 0.3, 0.9},
      {0.3, 0.3, 0.9},    {-0.3, -0.3, 0.9}, {0.3, -0.3, 1.1},  {0.0, 0.0, 0.7},   {0.0, 0.3, 0.3}};
  for (size_t i = 0; i < centres.size(); ++i)
    tags.push_back({"tag" + std::to_string(i), static_cast<int>(i), centres[i], {0, -1, 0}});
  return tags;
}

bool ReadVector3(const nlohmann::json& j, const char* key, Eigen::Vector3d* v, std::string* error) {
  if (!j.contains(key)) return true;
  const auto& a = j[key];
  if (!a.is_array() || a.size() != 3 || !a[0].is_number() || !a[1].is_number() || !a[2].is_number()) {
    *error = std::string(key) + ": expected [x, y, z]";
    return false;
  }
  *v = Eigen::Vector3d(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  return true;
}

// A number of type T; for integers, only values T can hold (a huge number
// would otherwise be undefined behaviour in the conversion).
template <typename T>
bool ReadNumberValue(const nlohmann::json& v, const std::string& key, T* value, std::string* error) {
  if (!v.is_number()) {
    *error = key + ": expected a number";
    return false;
  }
  if constexpr (std::is_integral_v<T>) {
    const double d = v.get<double>();
    if (!(d >= static_cast<double>(std::numeric_limits<T>::lowest()) &&
          d <= static_cast<double>(std::numeric_limits<T>::max()))) {
      *error = key + ": out of range";
      return false;
    }
  }
  *value = v.get<T>();
  return true;
}

template <typename T>
bool ReadNumber(const nlohmann::json& j, const char* key, T* value, std::string* error) {
  return !j.contains(key) || ReadNumberValue(j[key], key, value, error);
}

bool ReadCamera(const nlohmann::json& j, int index, SynthCamera* c, std::string* error) {
  c->name = j.value("name", "cam" + std::to_string(index + 1));
  if (j.contains("size")) {
    if (!j["size"].is_array() || j["size"].size() != 2) {
      *error = "size: expected [width, height]";
      return false;
    }
    if (!ReadNumberValue(j["size"][0], "size", &c->width, error) ||
        !ReadNumberValue(j["size"][1], "size", &c->height, error))
      return false;
    c->principal_point = Eigen::Vector2d((c->width - 1) / 2.0, (c->height - 1) / 2.0);
  }
  if (j.contains("principal_point")) {
    c->principal_point = Eigen::Vector2d(j["principal_point"][0].get<double>(), j["principal_point"][1].get<double>());
  }
  if (!ReadNumber(j, "focal_px", &c->focal_px, error) || !ReadNumber(j, "k1", &c->k1, error) ||
      !ReadNumber(j, "k2", &c->k2, error) || !ReadVector3(j, "position", &c->position, error) ||
      !ReadVector3(j, "look_at", &c->look_at, error) || !ReadNumber(j, "offset_s", &c->offset_s, error) ||
      !ReadNumber(j, "rate_ppm", &c->rate_ppm, error) || !ReadNumber(j, "exposure_s", &c->exposure_s, error) ||
      !ReadNumber(j, "line_time_s", &c->line_time_s, error) || !ReadNumber(j, "noise_sigma", &c->noise_sigma, error) ||
      !ReadNumber(j, "crf", &c->crf, error))
    return false;
  if (j.contains("fps")) {
    if (!j["fps"].is_number()) {
      *error = "fps: expected a number";
      return false;
    }
    const double fps = j["fps"].get<double>();
    if (!(fps > 0.0 && fps <= 10000.0)) {
      *error = "fps: expected a rate between 0 and 10000";
      return false;
    }
    // NTSC rates are 1000/1001 of an integer: keep them exact.
    const double ntsc = fps * 1001.0 / 1000.0;
    if (std::abs(ntsc - std::round(ntsc)) < 1e-3 && std::abs(fps - std::round(fps)) > 1e-3) {
      c->fps_num = static_cast<int>(std::round(ntsc)) * 1000;
      c->fps_den = 1001;
    } else if (std::abs(fps - std::round(fps)) < 1e-9) {
      c->fps_num = static_cast<int>(std::round(fps));
      c->fps_den = 1;
    } else {
      c->fps_num = static_cast<int>(std::round(fps * 1000));
      c->fps_den = 1000;
    }
  }
  const std::string scan = j.value("scan", "progressive");
  if (scan == "progressive")
    c->scan = SynthCamera::Scan::kProgressive;
  else if (scan == "tff")
    c->scan = SynthCamera::Scan::kTopFieldFirst;
  else if (scan == "bff")
    c->scan = SynthCamera::Scan::kBottomFieldFirst;
  else {
    *error = "scan: expected progressive, tff or bff";
    return false;
  }
  const std::string codec = j.value("codec", "h264");
  if (codec == "h264")
    c->codec = SynthCamera::Codec::kH264;
  else if (codec == "ffv1")
    c->codec = SynthCamera::Codec::kFfv1;
  else {
    *error = "codec: expected h264 or ffv1";
    return false;
  }
  if (c->width <= 0 || c->height <= 0 || c->width > 16384 || c->height > 16384 || c->width % 2 || c->height % 2 ||
      !(c->focal_px > 0) || c->fps_num <= 0 || c->exposure_s < 0 || c->noise_sigma < 0 || c->line_time_s < 0 ||
      (c->look_at - c->position).norm() == 0) {
    *error =
        "size (even, at most 16384), focal_px, fps must be positive; exposure_s, noise_sigma, line_time_s >= 0; "
        "look_at must differ from position";
    return false;
  }
  return true;
}

}  // namespace

std::string LandmarkMarkerName(const SynthScene& scene, int i) {
  if (scene.body_markers == SynthScene::BodyMarkers::kSpheres) return kLandmarkNames[i];
  return "tag" + std::to_string(scene.body_first_id + i);
}

namespace {
bool SceneFromJsonUnchecked(const nlohmann::json& j, SynthScene* s, std::string* error) {
  *s = SynthScene{};
  if (!j.is_object()) {
    *error = "a scene is a JSON object";
    return false;
  }
  if (!ReadNumber(j, "seed", &s->seed, error) || !ReadNumber(j, "duration_s", &s->duration_s, error) ||
      !ReadNumber(j, "body_tag_size_m", &s->body_tag_size_m, error) ||
      !ReadNumber(j, "body_first_id", &s->body_first_id, error) ||
      !ReadNumber(j, "lighting_variation", &s->lighting_variation, error) ||
      !ReadNumber(j, "supersampling", &s->supersampling, error) ||
      !ReadNumber(j, "blur_samples", &s->blur_samples, error) ||
      !ReadNumber(j, "sphere_radius_m", &s->sphere_radius_m, error))
    return false;
  s->family = j.value("family", "tag36h11");
  const std::string markers = j.value("body_markers", "tags");
  if (markers == "tags")
    s->body_markers = SynthScene::BodyMarkers::kTags;
  else if (markers == "spheres")
    s->body_markers = SynthScene::BodyMarkers::kSpheres;
  else {
    *error = "body_markers: expected tags or spheres";
    return false;
  }
  const std::string movement = j.value("movement", "giant_circle");
  if (movement == "vault")
    s->movement = SynthScene::Movement::kVault;
  else if (movement == "tumble")
    s->movement = SynthScene::Movement::kTumble;
  else if (movement == "giant_circle")
    s->movement = SynthScene::Movement::kGiantCircle;
  else if (movement == "rings")
    s->movement = SynthScene::Movement::kRings;
  else {
    *error = "movement: expected vault, tumble, giant_circle or rings";
    return false;
  }
  const std::string background = j.value("background", "textured");
  if (background == "plain")
    s->background = SynthScene::Background::kPlain;
  else if (background == "textured")
    s->background = SynthScene::Background::kTextured;
  else if (background == "cluttered")
    s->background = SynthScene::Background::kCluttered;
  else {
    *error = "background: expected plain, textured or cluttered";
    return false;
  }
  const nlohmann::json object = j.value("object", nlohmann::json::object());
  const std::string kind = object.value("kind", "frame");
  s->object_name = kind;
  if (!ReadNumber(object, "tag_size_m", &s->object_tag_size_m, error) ||
      !ReadNumber(object, "visible_until_s", &s->object_visible_until_s, error))
    return false;
  if (kind == "frame")
    s->object = PoleFrame();
  else if (kind == "cube")
    s->object = LabCube();
  else if (kind == "points") {
    for (const auto& p : object.value("points", nlohmann::json::array())) {
      ObjectTag t;
      if (!p.is_object() || !ReadNumber(p, "id", &t.id, error)) {
        if (!p.is_object()) *error = "object.points: expected objects {\"id\", \"xyz\", \"normal\"}";
        return false;
      }
      t.name = "tag" + std::to_string(t.id);
      if (!ReadVector3(p, "xyz", &t.centre, error) || !ReadVector3(p, "normal", &t.normal, error)) return false;
      t.normal.normalize();
      s->object.push_back(t);
    }
  } else {
    *error = "object.kind: expected frame, cube or points";
    return false;
  }
  if (!j.contains("cameras") || !j["cameras"].is_array() || j["cameras"].empty()) {
    *error = "cameras: expected a non-empty array";
    return false;
  }
  for (size_t i = 0; i < j["cameras"].size(); ++i) {
    SynthCamera c;
    if (!ReadCamera(j["cameras"][i], static_cast<int>(i), &c, error)) {
      *error = "cameras[" + std::to_string(i) + "]: " + *error;
      return false;
    }
    s->cameras.push_back(c);
  }
  if (!(s->duration_s > 0 && s->duration_s <= 86400) || s->supersampling < 1 || s->supersampling > 16 ||
      s->blur_samples < 1 || s->blur_samples > 100 || !(s->body_tag_size_m > 0) || !(s->object_tag_size_m > 0) ||
      !(s->sphere_radius_m > 0 && s->sphere_radius_m < 1)) {
    *error =
        "duration_s (up to a day), body_tag_size_m, object.tag_size_m must be > 0; sphere_radius_m 0 to 1 m; "
        "supersampling 1 to 16, blur_samples 1 to 100";
    return false;
  }
  return true;
}
}  // namespace

// The checks above name the key for the mistakes users make; a value of a
// type nobody expects (a number where a name goes...) is caught here.
bool SceneFromJson(const nlohmann::json& j, SynthScene* s, std::string* error) {
  try {
    return SceneFromJsonUnchecked(j, s, error);
  } catch (const nlohmann::json::exception& e) {
    *error = std::string("a value has the wrong type (") + e.what() + ")";
    return false;
  }
}

nlohmann::json ObjectJson(const SynthScene& s) {
  nlohmann::json j = {{"name", s.object_name},
                      {"units", "m"},
                      {"family", s.family},
                      {"tag_size_m", s.object_tag_size_m},
                      {"points", nlohmann::json::array()}};
  for (const ObjectTag& t : s.object)
    j["points"].push_back({{"name", t.name}, {"xyz", {t.centre.x(), t.centre.y(), t.centre.z()}}});
  return j;
}

}  // namespace dltsync
