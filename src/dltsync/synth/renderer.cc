#include "dltsync/synth/renderer.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "dltsync/markers/tag_family.h"

namespace dltsync {
namespace {

constexpr float kBlack = 25.0f, kWhite = 230.0f;

struct Pattern {
  int total = 0;        // cells across the whole plate (white margin included)
  double cell_m = 0.0;  // cell size
  std::vector<unsigned char> cells;
};

// A plate (or, with sphere_radius > 0, a sphere) placed in the camera frame
// at one instant.
struct PlacedPlate {
  const Pattern* pattern = nullptr;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), axis_x = Eigen::Vector3d::Zero(), axis_y = Eigen::Vector3d::Zero(),
                  normal = Eigen::Vector3d::Zero();  // camera frame
  double sphere_radius = 0.0;                        // m; 0: a plate
  double depth = 0.0;
  int u0 = 0, u1 = -1, v0 = 0, v1 = -1;  // pixel bounding box
};

// A sphere marker's grey level: bright, a little darker towards its limb.
constexpr float kSphereLimb = 200.0f, kSphereCentre = 235.0f;

std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace

struct Renderer::Impl {
  const SynthScene& scene;
  const SynthCamera& cam;
  int camera_index;
  Eigen::Matrix3d r_cam;  // cam_from_world
  std::map<int, Pattern> patterns;
  std::vector<Eigen::Vector2f> undistort;  // (width + 2) x (height + 2) grid from (-1, -1), if distorted
  std::vector<float> background, background_with_object;

  Impl(const SynthScene& s, int c) : scene(s), cam(s.cameras[c]), camera_index(c) {
    r_cam = cam.CamFromWorldRotation();
    TagFamily family(s.family);
    const auto add_pattern = [&](int id, double size_m) {
      if (patterns.count(id) || !family.ok() || id < 0 || id >= family.num_codes()) return;
      Pattern p;
      int at_border = 0;
      p.cells = family.Pattern(id, &p.total, &at_border);
      p.cell_m = size_m / at_border;
      patterns[id] = std::move(p);
    };
    for (int i = 0; i < kNumLandmarks; ++i) add_pattern(s.body_first_id + i, s.body_tag_size_m);
    for (const ObjectTag& t : s.object) add_pattern(t.id, s.object_tag_size_m);
    if (cam.k1 != 0.0 || cam.k2 != 0.0) {
      undistort.resize(static_cast<size_t>(cam.width + 2) * (cam.height + 2));
      for (int v = -1; v <= cam.height; ++v)
        for (int u = -1; u <= cam.width; ++u)
          undistort[static_cast<size_t>(v + 1) * (cam.width + 2) + (u + 1)] =
              cam.Undistort(Eigen::Vector2d(u, v)).cast<float>();
    }
    background = MakeBackground();
    background_with_object = background;
    std::vector<PlacedPlate> object_plates;
    for (const ObjectTag& t : s.object) {
      const Eigen::Vector3d up = std::abs(t.normal.z()) > 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d x = up.cross(t.normal).normalized();
      const Eigen::Vector3d y = t.normal.cross(x);
      PlacedPlate p;
      if (Place(patterns.count(t.id) ? &patterns[t.id] : nullptr, t.centre, x, y, &p)) object_plates.push_back(p);
    }
    Paint(&object_plates, &background_with_object, [](int) {});
  }

  Eigen::Vector2d Normalised(double u, double v) const {
    if (undistort.empty())
      return {(u - cam.principal_point.x()) / cam.focal_px, (v - cam.principal_point.y()) / cam.focal_px};
    const double gu = std::clamp(u + 1.0, 0.0, cam.width + 0.999), gv = std::clamp(v + 1.0, 0.0, cam.height + 0.999);
    const int iu = std::min(static_cast<int>(gu), cam.width), iv = std::min(static_cast<int>(gv), cam.height);
    const double fu = gu - iu, fv = gv - iv;
    const int w = cam.width + 2;
    const auto at = [&](int a, int b) { return undistort[static_cast<size_t>(b) * w + a].cast<double>(); };
    return (1 - fv) * ((1 - fu) * at(iu, iv) + fu * at(iu + 1, iv)) +
           fv * ((1 - fu) * at(iu, iv + 1) + fu * at(iu + 1, iv + 1));
  }

  std::vector<float> MakeBackground() const {
    std::vector<float> bg(static_cast<size_t>(cam.width) * cam.height, 110.0f);
    if (scene.background == SynthScene::Background::kPlain) return bg;
    std::mt19937 rng(static_cast<std::uint32_t>(Mix(scene.seed * 131 + camera_index)));
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    // A smooth texture: a few dozen random low-frequency waves.
    struct Wave {
      double ku, kv, phase, amp;
    };
    std::vector<Wave> waves;
    for (int i = 0; i < 24; ++i)
      waves.push_back({(uni(rng) - 0.5) * 0.08, (uni(rng) - 0.5) * 0.08, uni(rng) * 6.283, 4.0 + 6.0 * uni(rng)});
    for (int v = 0; v < cam.height; ++v)
      for (int u = 0; u < cam.width; ++u) {
        double value = 110.0;
        for (const Wave& w : waves) value += w.amp * std::sin(w.ku * u + w.kv * v + w.phase);
        bg[static_cast<size_t>(v) * cam.width + u] = static_cast<float>(value);
      }
    if (scene.background == SynthScene::Background::kCluttered) {
      for (int i = 0; i < 60; ++i) {
        const double cu = uni(rng) * cam.width, cv = uni(rng) * cam.height;
        const double ru = 10 + 60 * uni(rng), rv = 10 + 60 * uni(rng);
        const float grey = static_cast<float>(30 + 190 * uni(rng));
        const bool ellipse = uni(rng) < 0.5;
        for (int v = std::max(0, static_cast<int>(cv - rv)); v < std::min(cam.height, static_cast<int>(cv + rv)); ++v)
          for (int u = std::max(0, static_cast<int>(cu - ru)); u < std::min(cam.width, static_cast<int>(cu + ru));
               ++u) {
            const double du = (u - cu) / ru, dv = (v - cv) / rv;
            if (!ellipse || du * du + dv * dv <= 1.0) bg[static_cast<size_t>(v) * cam.width + u] = grey;
          }
      }
    }
    return bg;
  }

  // Places a plate (world centre and axes) in the camera frame; false if it
  // faces away or is behind the camera or off the image.
  bool Place(const Pattern* pattern, const Eigen::Vector3d& centre, const Eigen::Vector3d& x, const Eigen::Vector3d& y,
             PlacedPlate* out) const {
    if (pattern == nullptr) return false;
    out->pattern = pattern;
    out->centre = r_cam * (centre - cam.position);
    out->axis_x = r_cam * x;
    out->axis_y = r_cam * y;
    out->normal = out->axis_x.cross(out->axis_y);
    out->depth = out->centre.z();
    if (out->normal.dot(-out->centre) <= 0.0 || out->centre.z() <= 0.05) return false;
    const double half = 0.5 * pattern->total * pattern->cell_m;
    double umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30;
    for (int cx = -1; cx <= 1; cx += 2)
      for (int cy = -1; cy <= 1; cy += 2) {
        Eigen::Vector2d uv;
        if (!cam.Project(centre + half * (cx * x + cy * y), &uv)) return false;
        umin = std::min(umin, uv.x()), umax = std::max(umax, uv.x());
        vmin = std::min(vmin, uv.y()), vmax = std::max(vmax, uv.y());
      }
    out->u0 = std::max(0, static_cast<int>(std::floor(umin)) - 2);
    out->u1 = std::min(cam.width - 1, static_cast<int>(std::ceil(umax)) + 2);
    out->v0 = std::max(0, static_cast<int>(std::floor(vmin)) - 2);
    out->v1 = std::min(cam.height - 1, static_cast<int>(std::ceil(vmax)) + 2);
    return out->u0 <= out->u1 && out->v0 <= out->v1;
  }

  // Places a sphere of the given radius centred at a world point; false if
  // behind the camera or off the image.
  bool PlaceSphere(const Eigen::Vector3d& centre, double radius, PlacedPlate* out) const {
    out->pattern = nullptr;
    out->sphere_radius = radius;
    out->centre = r_cam * (centre - cam.position);
    out->depth = out->centre.z();
    if (out->centre.z() <= radius + 0.05) return false;
    Eigen::Vector2d middle;
    if (!cam.Project(centre, &middle)) return false;
    double reach = 0.0;
    for (int axis = 0; axis < 2; ++axis)
      for (int sign = -1; sign <= 1; sign += 2) {
        Eigen::Vector2d uv;
        if (!cam.Project(centre + sign * radius * r_cam.row(axis).transpose(), &uv)) return false;
        reach = std::max(reach, (uv - middle).norm());
      }
    reach = 1.3 * reach + 2.0;  // the limb lies a little beyond the axes' points in perspective
    out->u0 = std::max(0, static_cast<int>(std::floor(middle.x() - reach)));
    out->u1 = std::min(cam.width - 1, static_cast<int>(std::ceil(middle.x() + reach)));
    out->v0 = std::max(0, static_cast<int>(std::floor(middle.y() - reach)));
    out->v1 = std::min(cam.height - 1, static_cast<int>(std::ceil(middle.y() + reach)));
    return out->u0 <= out->u1 && out->v0 <= out->v1;
  }

  // Paints plates far to near into image (supersampled coverage). rows_hook
  // lets the caller re-place plates per row (rolling shutter); here unused.
  template <typename Hook>
  void Paint(std::vector<PlacedPlate>* plates, std::vector<float>* image, Hook) const {
    std::sort(plates->begin(), plates->end(),
              [](const PlacedPlate& a, const PlacedPlate& b) { return a.depth > b.depth; });
    for (const PlacedPlate& p : *plates) PaintRows(p, p.v0, p.v1, image);
  }

  // Supersampled coverage of one plate or sphere over rows [v_begin, v_end]:
  // shade(d, &grey) says whether a sample's ray d = (x, y, 1) (camera frame,
  // undistorted) meets it, and with what grey level; the pixel becomes the
  // mix of what it was and the grey levels by the share of samples that hit.
  template <typename Shade>
  void PaintCoverage(const PlacedPlate& p, int v_begin, int v_end, std::vector<float>* image,
                     const Shade& shade) const {
    const int n = scene.supersampling;
    const double inv = 1.0 / n;
    for (int v = std::max(v_begin, p.v0); v <= std::min(v_end, p.v1); ++v)
      for (int u = p.u0; u <= p.u1; ++u) {
        double sum = 0.0, grey = 0.0;
        int hits = 0;
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) {
            const Eigen::Vector2d xy = Normalised(u + (i + 0.5) * inv - 0.5, v + (j + 0.5) * inv - 0.5);
            if (!shade(Eigen::Vector3d(xy.x(), xy.y(), 1.0), &grey)) continue;
            sum += grey;
            ++hits;
          }
        if (hits == 0) continue;
        float& pixel = (*image)[static_cast<size_t>(v) * cam.width + u];
        const double alpha = static_cast<double>(hits) / (n * n);
        pixel = static_cast<float>((1.0 - alpha) * pixel + sum / (n * n));
      }
  }

  void PaintRows(const PlacedPlate& p, int v_begin, int v_end, std::vector<float>* image) const {
    if (p.sphere_radius > 0.0) {
      // The ray meets the sphere (centre c, radius r) when its distance from
      // c, |c x d| / |d|, is below r (and c lies ahead).
      const double r2 = p.sphere_radius * p.sphere_radius;
      PaintCoverage(p, v_begin, v_end, image, [&](const Eigen::Vector3d& d, double* grey) {
        const double dist2 = p.centre.cross(d).squaredNorm() / d.squaredNorm();
        if (dist2 >= r2 || p.centre.dot(d) <= 0.0) return false;
        *grey = kSphereLimb + (kSphereCentre - kSphereLimb) * std::sqrt(1.0 - dist2 / r2);
        return true;
      });
      return;
    }
    const double half_cells = 0.5 * p.pattern->total;
    const double inv_cell = 1.0 / p.pattern->cell_m;
    const double nc = p.normal.dot(p.centre);
    PaintCoverage(p, v_begin, v_end, image, [&](const Eigen::Vector3d& d, double* grey) {
      const double nd = p.normal.dot(d);
      if (std::abs(nd) < 1e-12) return false;
      const double s = nc / nd;
      if (s <= 0.0) return false;
      const Eigen::Vector3d local = s * d - p.centre;
      const double col = local.dot(p.axis_x) * inv_cell + half_cells;
      // Pattern rows run down the plate: image-like, row 0 at the top.
      const double row = half_cells - local.dot(p.axis_y) * inv_cell;
      if (col < 0 || row < 0 || col >= p.pattern->total || row >= p.pattern->total) return false;
      const unsigned char cell =
          p.pattern->cells[static_cast<size_t>(row) * p.pattern->total + static_cast<size_t>(col)];
      *grey = cell ? kWhite : kBlack;
      return true;
    });
  }

  std::vector<PlacedPlate> BodyPlates(double true_time) const {
    const auto body = BodyAt(scene.movement, true_time, scene.duration_s);
    std::vector<PlacedPlate> plates;
    for (int i = 0; i < kNumLandmarks; ++i) {
      if (scene.body_markers == SynthScene::BodyMarkers::kSpheres) {
        PlacedPlate p;
        if (PlaceSphere(body[i].position, scene.sphere_radius_m, &p)) plates.push_back(p);
        continue;
      }
      const auto it = patterns.find(scene.body_first_id + i);
      PlacedPlate p;
      if (Place(it == patterns.end() ? nullptr : &it->second, body[i].position, body[i].plate_x, body[i].plate_y, &p))
        plates.push_back(p);
    }
    return plates;
  }

  // The image of one instant (before lighting and noise) into out.
  void RenderInstant(double true_time, std::vector<float>* out) const {
    const bool object = scene.object_visible_until_s < 0 || true_time < scene.object_visible_until_s;
    *out = object ? background_with_object : background;
    if (cam.line_time_s == 0.0) {
      auto plates = BodyPlates(true_time);
      Paint(&plates, out, [](int) {});
      return;
    }
    // Rolling shutter: each row at its own instant (core/rolling_shutter.h).
    for (int v = 0; v < cam.height; ++v) {
      auto plates = BodyPlates(true_time + cam.line_time_s * cam.rate() * v);
      std::sort(plates.begin(), plates.end(),
                [](const PlacedPlate& a, const PlacedPlate& b) { return a.depth > b.depth; });
      for (const PlacedPlate& p : plates) PaintRows(p, v, v, out);
    }
  }

  double Gain(double true_time) const {
    return 1.0 + scene.lighting_variation * std::sin(2 * 3.14159265358979 * true_time / 3.1 + 0.7 * camera_index);
  }
};

Renderer::Renderer(const SynthScene& scene, int camera) : impl_(std::make_unique<Impl>(scene, camera)) {}
Renderer::~Renderer() = default;

int Renderer::num_frames() const {
  return static_cast<int>(std::floor(impl_->scene.duration_s * impl_->cam.fps() + 1e-9));
}

std::vector<RenderSample> Renderer::Samples(int k) const {
  const SynthCamera& c = impl_->cam;
  const double t = static_cast<double>(k) * c.fps_den / c.fps_num;
  if (c.scan == SynthCamera::Scan::kProgressive) return {{k, k, -1, t, c.TrueTime(t)}};
  const int first = c.scan == SynthCamera::Scan::kTopFieldFirst ? 0 : 1;
  const double half = 0.5 * c.fps_den / c.fps_num;
  return {{2 * k, k, first, t, c.TrueTime(t)}, {2 * k + 1, k, 1 - first, t + half, c.TrueTime(t + half)}};
}

void Renderer::RenderFrame(int k, GrayImage* image) const {
  const Impl& m = *impl_;
  const SynthCamera& c = m.cam;
  *image = GrayImage(c.width, c.height);
  std::vector<float> acc(static_cast<size_t>(c.width) * c.height, 0.0f), instant;
  const int blur = c.exposure_s > 0.0 ? m.scene.blur_samples : 1;
  for (const RenderSample& s : Samples(k)) {
    std::fill(acc.begin(), acc.end(), 0.0f);
    for (int b = 0; b < blur; ++b) {
      const double offset = blur > 1 ? c.exposure_s * ((b + 0.5) / blur - 0.5) : 0.0;
      m.RenderInstant(s.true_time_s + offset * c.rate(), &instant);
      for (size_t i = 0; i < acc.size(); ++i) acc[i] += instant[i];
    }
    const double gain = m.Gain(s.true_time_s) / blur;
    std::mt19937_64 rng(Mix(Mix(m.scene.seed) ^ (static_cast<std::uint64_t>(m.camera_index) << 32) ^ s.index));
    std::normal_distribution<double> noise(0.0, c.noise_sigma);
    for (int v = 0; v < c.height; ++v) {
      if (s.field_parity >= 0 && (v % 2) != s.field_parity) continue;
      for (int u = 0; u < c.width; ++u) {
        const size_t i = static_cast<size_t>(v) * c.width + u;
        double value = gain * acc[i];
        if (c.noise_sigma > 0) value += noise(rng);
        image->pixels[i] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
      }
    }
  }
}

Renderer::LandmarkTruth Renderer::Truth(const RenderSample& s) const {
  const Impl& m = *impl_;
  const SynthCamera& c = m.cam;
  LandmarkTruth truth;
  const auto body = BodyAt(m.scene.movement, s.true_time_s, m.scene.duration_s);
  for (int i = 0; i < kNumLandmarks; ++i) {
    truth.point_in_world[i] = body[i].position;
    Eigen::Vector2d uv(0, 0);
    bool ok = c.Project(body[i].position, &uv);
    // Rolling shutter: the row that sees the landmark sets its instant.
    for (int it = 0; ok && c.line_time_s > 0.0 && it < 4; ++it) {
      const double t = s.true_time_s + c.line_time_s * c.rate() * uv.y();
      const auto moved = BodyAt(m.scene.movement, t, m.scene.duration_s);
      ok = c.Project(moved[i].position, &uv);
    }
    const Eigen::Vector3d centre = m.r_cam * (truth.point_in_world[i] - c.position);
    const Eigen::Vector3d normal = m.r_cam * body[i].plate_x.cross(body[i].plate_y);
    truth.uv_px[i] = uv;
    const bool facing = m.scene.body_markers == SynthScene::BodyMarkers::kSpheres || normal.dot(-centre) > 0.0;
    truth.visible[i] = ok && uv.x() >= 0 && uv.y() >= 0 && uv.x() <= c.width - 1 && uv.y() <= c.height - 1 && facing;
  }
  return truth;
}

}  // namespace dltsync
