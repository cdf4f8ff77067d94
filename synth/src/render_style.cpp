#include "render_style.h"

#include <cmath>
#include <initializer_list>
#include <numbers>

namespace dmoe::synth::render_detail {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// --- palette (BGR, 0..255 before lighting) ---
constexpr Bgr kGlass{72, 58, 48};
constexpr Bgr kDark{32, 32, 34};
constexpr Bgr kTyre{22, 22, 24};
constexpr Bgr kHeadlight{205, 238, 250};
constexpr Bgr kTaillight{45, 45, 150};
constexpr Bgr kBrakeLight{50, 50, 255};
constexpr Bgr kWhite{238, 238, 238};
constexpr Bgr kEmergencyRed{40, 35, 215};
constexpr Bgr kPoliceBlue{100, 38, 16};
constexpr Bgr kFireRed{34, 30, 205};
constexpr Bgr kSirenRed{60, 60, 255};
constexpr Bgr kSirenBlue{255, 110, 40};
constexpr Bgr kSirenWhite{255, 255, 255};
constexpr Bgr kOrange{10, 115, 255};
constexpr Bgr kCargo{205, 208, 212};
constexpr Bgr kSkin{120, 158, 205};
constexpr Bgr kTrousers{75, 52, 40};

enum FaceBits : unsigned {
  kTop = 1,
  kBottom = 2,
  kFront = 4,
  kBack = 8,
  kLeft = 16,
  kRight = 32,
  kSides = kFront | kBack | kLeft | kRight,
  kNoBottom = kTop | kSides,
};

// A tapered box: bottom rectangle at z0, top rectangle at z1 (local metres).
struct Part {
  double bx0, bx1, by0, by1, z0;
  double tx0, tx1, ty0, ty1, z1;
  Bgr top, front, back, side;
  bool emissive = false;
  unsigned faces = kNoBottom;
};

void add_quad(std::vector<LocalFace>& out, const V3& a, const V3& b, const V3& c, const V3& d, const V3& inside,
              Bgr colour, bool emissive) {
  LocalFace f;
  f.p = {a, b, c, d};
  f.n = 4;
  // Newell normal, oriented away from the part's centre.
  V3 n = V3::Zero();
  for (int i = 0; i < 4; ++i) {
    const V3& p = f.p[static_cast<std::size_t>(i)];
    const V3& q = f.p[static_cast<std::size_t>((i + 1) % 4)];
    n += V3((p.y() - q.y()) * (p.z() + q.z()), (p.z() - q.z()) * (p.x() + q.x()), (p.x() - q.x()) * (p.y() + q.y()));
  }
  if (n.squaredNorm() < 1e-18) return;  // degenerate (zero-size) face
  n.normalize();
  const V3 centre = (a + b + c + d) / 4.0;
  if (n.dot(centre - inside) < 0) n = -n;
  f.normal = n;
  f.colour = colour;
  f.emissive = emissive;
  out.push_back(f);
}

void add_part(std::vector<LocalFace>& out, const Part& p) {
  const V3 b00(p.bx0, p.by0, p.z0), b10(p.bx1, p.by0, p.z0), b11(p.bx1, p.by1, p.z0), b01(p.bx0, p.by1, p.z0);
  const V3 t00(p.tx0, p.ty0, p.z1), t10(p.tx1, p.ty0, p.z1), t11(p.tx1, p.ty1, p.z1), t01(p.tx0, p.ty1, p.z1);
  const V3 inside = (b00 + b10 + b11 + b01 + t00 + t10 + t11 + t01) / 8.0;
  if (p.faces & kTop) add_quad(out, t00, t10, t11, t01, inside, p.top, p.emissive);
  if (p.faces & kBottom) add_quad(out, b00, b10, b11, b01, inside, p.side * 0.6f, p.emissive);
  if (p.faces & kFront) add_quad(out, b10, b11, t11, t10, inside, p.front, p.emissive);
  if (p.faces & kBack) add_quad(out, b00, b01, t01, t00, inside, p.back, p.emissive);
  if (p.faces & kRight) add_quad(out, b01, b11, t11, t01, inside, p.side, p.emissive);
  if (p.faces & kLeft) add_quad(out, b00, b10, t10, t00, inside, p.side, p.emissive);
}

// Builds parts in coordinates normalised to the actor box: x, y in [-1, 1] of
// the half extents, z in [0, 1] from the bottom to the top of the box.
struct Builder {
  double ex, ey, ez;
  std::vector<LocalFace>& out;

  double X(double f) const { return f * ex; }
  double Y(double f) const { return f * ey; }
  double Z(double f) const { return -ez + 2.0 * ez * f; }

  // Straight box.
  void box(double x0, double x1, double y0, double y1, double z0, double z1, Bgr c, unsigned faces = kNoBottom,
           bool emissive = false) {
    tapered(x0, x1, y0, y1, z0, x0, x1, y0, y1, z1, c, c, c, c, faces, emissive);
  }
  void tapered(double bx0, double bx1, double by0, double by1, double z0, double tx0, double tx1, double ty0,
               double ty1, double z1, Bgr top, Bgr front, Bgr back, Bgr side, unsigned faces = kNoBottom,
               bool emissive = false) {
    Part p{X(bx0), X(bx1), Y(by0), Y(by1), Z(z0), X(tx0), X(tx1), Y(ty0), Y(ty1), Z(z1),
           top,    front,  back,   side,   emissive, faces};
    add_part(out, p);
  }
  // A thin band wrapped around the box between heights z0 and z1 (no caps),
  // `grow` metres outside the box.
  void band(double x0, double x1, double z0, double z1, Bgr c, double grow = 0.02, unsigned faces = kSides) {
    Part p{X(x0) - grow, X(x1) + grow, -ey - grow, ey + grow, Z(z0),
           X(x0) - grow, X(x1) + grow, -ey - grow, ey + grow, Z(z1),
           c,            c,            c,          c,         false, faces};
    add_part(out, p);
  }
  // A lamp on the front (+x) or back (-x) face: a 2 cm thick plate.
  void lamp_x(bool front, double y0, double y1, double z0, double z1, Bgr c, bool emissive) {
    const double x = front ? ex : -ex;
    const double x0 = front ? x : x - 0.02, x1 = front ? x + 0.02 : x;
    Part p{x0, x1, Y(y0), Y(y1), Z(z0), x0, x1, Y(y0), Y(y1), Z(z1), c, c, c, c, emissive, kSides | kTop};
    add_part(out, p);
  }
  void head_and_tail_lights(const ActorBox& a, double z0, double z1) {
    for (double s : {-1.0, 1.0}) {
      const double y0 = s > 0 ? 0.55 : -0.9, y1 = s > 0 ? 0.9 : -0.55;
      lamp_x(true, y0, y1, z0, z1, kHeadlight, true);
      lamp_x(false, y0, y1, z0 + 0.04, z1 + 0.04, a.brake_lights ? kBrakeLight : kTaillight, a.brake_lights);
    }
  }
  // Roof light bar split in two halves across y; the lit half alternates when the siren is on.
  void light_bar(const ActorBox& a, double time_s, double x0, double x1, double z0, double z1, Bgr left,
                 Bgr right) {
    const bool phase = std::fmod(std::floor(std::abs(time_s) * 4.0), 2.0) >= 1.0;  // 2 Hz flashing
    const bool left_lit = a.siren_on && !phase, right_lit = a.siren_on && phase;
    const Bgr lc = left_lit ? left : left * 0.45f, rc = right_lit ? right : right * 0.45f;
    tapered(x0, x1, -0.7, 0.0, z0, x0, x1, -0.7, 0.0, z1, lc, lc, lc, lc, kNoBottom, left_lit);
    tapered(x0, x1, 0.0, 0.7, z0, x0, x1, 0.0, 0.7, z1, rc, rc, rc, rc, kNoBottom, right_lit);
  }

  // Wheels at normalised x positions (radius in metres, clamped to the box)
  // sticking 3 cm out of a body of half width 0.97, and a dark underbody.
  void wheels(std::initializer_list<double> xs, double radius) {
    const double r = std::min(radius, 0.45 * ez);
    const double zt = r / ez;  // 2r over the height 2ez
    const double hx = r / ex;
    for (double x : xs) {
      box(x - hx, x + hx, -1, -0.74, 0.0, zt, kTyre);
      box(x - hx, x + hx, 0.74, 1, 0.0, zt, kTyre);
    }
    box(-0.92, 0.92, -0.74, 0.74, 0.04, zt, kDark);
  }

  // Shapes shared by classes.
  void car_shape(const ActorBox& a, Bgr body, Bgr roof, double roof_z = 1.0) {
    wheels({-0.64, 0.66}, 0.33);
    box(-1, 1, -0.97, 0.97, 0.14, 0.6, body);
    tapered(-0.62, 0.34, -0.94, 0.94, 0.6, -0.45, 0.06, -0.8, 0.8, roof_z, roof, kGlass, kGlass, kGlass);
    head_and_tail_lights(a, 0.36, 0.48);
  }
  void van_shape(const ActorBox& a, Bgr body, double roof_z = 1.0) {
    wheels({-0.66, 0.68}, 0.36);
    box(-1, 1, -0.97, 0.97, 0.12, 0.46, body);
    tapered(-1, 0.62, -0.98, 0.98, 0.46, -1, 0.36, -0.94, 0.94, roof_z, body, kGlass, body, body);
    head_and_tail_lights(a, 0.3, 0.4);
  }
};

}  // namespace

float Lighting::shade(const V3& n) const {
  const double k = ambient * (0.84 + 0.16 * n.z()) + direct * std::max(0.0, n.dot(sun)) +
                   fill_k * std::max(0.0, n.dot(fill));
  return static_cast<float>(k);
}

float Lighting::ground_shade() const { return static_cast<float>(ambient + direct * std::max(0.0, sun.z())); }

float Lighting::fog_factor(double distance) const {
  return static_cast<float>(1.0 - std::exp(-fog_k * std::max(0.0, distance)));
}

Lighting lighting_from_sky(const SceneSky& sky) {
  Lighting l;
  const double alt = std::isfinite(sky.sun_altitude_deg) ? sky.sun_altitude_deg : 45.0;
  const double cloud = std::clamp(std::isfinite(sky.cloudiness) ? sky.cloudiness : 0.0, 0.0, 100.0) / 100.0;
  const double fog = std::clamp(std::isfinite(sky.fog_density) ? sky.fog_density : 0.0, 0.0, 100.0) / 100.0;
  const double rain = std::clamp(std::isfinite(sky.precipitation) ? sky.precipitation : 0.0, 0.0, 100.0) / 100.0;
  const double day = smoothstep(-8.0, 25.0, alt);  // 0 night .. 1 full day
  l.night = day < 0.2;

  const float fd = static_cast<float>(day);
  Bgr zenith = mix(Bgr{48, 24, 12}, Bgr{215, 148, 82}, fd);
  Bgr horizon = mix(Bgr{72, 52, 40}, Bgr{238, 218, 196}, fd);
  // Dusk / dawn: warm horizon for a low sun.
  const double dusk = std::max(0.0, 1.0 - std::abs(alt - 4.0) / 12.0) * (1.0 - cloud);
  horizon = mix(horizon, Bgr{90, 150, 235}, static_cast<float>(0.55 * dusk));
  // Overcast: towards grey.
  const Bgr grey = mix(Bgr{52, 50, 48}, Bgr{188, 186, 184}, fd);
  zenith = mix(zenith, grey, static_cast<float>(0.85 * cloud));
  horizon = mix(horizon, grey * 1.05f, static_cast<float>(0.85 * cloud));
  const float wet = static_cast<float>(1.0 - 0.28 * rain);
  zenith = zenith * wet;
  horizon = horizon * wet;
  const Bgr fog_grey = mix(Bgr{62, 62, 62}, Bgr{200, 200, 198}, fd) * wet;
  l.haze = mix(horizon, fog_grey, static_cast<float>(std::min(1.0, 1.5 * fog)));
  l.horizon = l.haze;
  l.zenith = mix(zenith, l.haze, static_cast<float>(fog));

  // Extinction: light haze on clear days (visibility ~2.5 km), down to ~25 m in dense fog.
  l.fog_k = 0.0012 + 0.045 * std::pow(fog, 1.3) + 0.006 * rain + 0.0008 * cloud;

  // Light: a fixed azimuth (deterministic, independent of the camera).
  const double az = 35.0 * kDeg;
  const double el = std::clamp(alt, 15.0, 70.0) * kDeg;
  l.sun = V3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const double faz = az + 150.0 * kDeg;
  l.fill = V3(std::cos(faz), std::sin(faz), 0.3).normalized();
  l.ambient = 0.34 + 0.40 * day + 0.06 * cloud * day;
  l.direct = 0.55 * day * (1.0 - 0.75 * cloud) * (1.0 - 0.6 * fog);
  l.fill_k = 0.16;
  l.shadow = 0.85 - 0.3 * (l.direct / 0.55);
  const float gs = l.ground_shade();
  l.far_ground = Bgr{72, 112, 88} * gs;
  return l;
}

Bgr sky_colour(const Lighting& l, double sin_elevation) {
  const double t = std::sqrt(std::clamp(sin_elevation, 0.0, 1.0));
  return mix(l.horizon, l.zenith, static_cast<float>(std::min(1.0, 1.3 * t)));
}

Bgr surface_colour(SurfaceKind kind) {
  switch (kind) {
    case SurfaceKind::kGrass: return {62, 122, 78};
    case SurfaceKind::kSidewalk: return {166, 170, 172};
    case SurfaceKind::kRoad: return {80, 80, 80};
    case SurfaceKind::kJunction: return {88, 94, 104};
    case SurfaceKind::kParking: return {122, 102, 90};
  }
  return {80, 80, 80};
}

Bgr marking_colour(MarkingStyle style) {
  switch (style) {
    case MarkingStyle::kSolidWhite:
    case MarkingStyle::kBrokenWhite: return {226, 226, 226};
    case MarkingStyle::kSolidYellow:
    case MarkingStyle::kDoubleYellow: return {40, 186, 228};
    case MarkingStyle::kStopLine: return {238, 238, 238};
  }
  return {226, 226, 226};
}

void build_actor_model(const ActorBox& a, double time_s, std::vector<LocalFace>& out) {
  const double ex = std::max(0.02, std::abs(a.extent.x()));
  const double ey = std::max(0.02, std::abs(a.extent.y()));
  const double ez = std::max(0.02, std::abs(a.extent.z()));
  Builder b{ex, ey, ez, out};
  const Bgr body{static_cast<float>(a.b), static_cast<float>(a.g), static_cast<float>(a.r)};
  switch (a.kind) {
    case ActorKind::kCar:
    case ActorKind::kParkedCar: b.car_shape(a, body, body); break;
    case ActorKind::kVan: b.van_shape(a, body); break;
    case ActorKind::kTruck:
      b.wheels({-0.78, -0.52, 0.78}, 0.5);
      b.box(0.6, 1, -0.97, 0.97, 0.1, 0.5, body);  // cab
      b.tapered(0.6, 1, -0.97, 0.97, 0.5, 0.6, 0.92, -0.95, 0.95, 0.78, body, kGlass, body, body);
      b.box(-1, 0.56, -0.97, 0.97, 0.2, 1.0, kCargo);
      b.head_and_tail_lights(a, 0.18, 0.28);
      break;
    case ActorKind::kBus:
      b.wheels({-0.66, 0.7}, 0.5);
      b.box(-1, 1, -0.97, 0.97, 0.1, 1.0, body);
      b.band(-1, 1, 0.5, 0.86, kGlass);
      b.head_and_tail_lights(a, 0.16, 0.24);
      break;
    case ActorKind::kMotorcycle:
    case ActorKind::kBicycle: {
      const bool moto = a.kind == ActorKind::kMotorcycle;
      b.box(-1, 1, moto ? -0.35 : -0.18, moto ? 0.35 : 0.18, 0.0, moto ? 0.55 : 0.5, kDark);
      b.box(-0.45, 0.15, -0.8, 0.8, 0.45, 0.86, body);
      b.box(-0.3, 0.02, -0.5, 0.5, 0.86, 1.0, moto ? kDark * 1.4f : kSkin);
      if (moto) b.lamp_x(true, -0.3, 0.3, 0.35, 0.48, kHeadlight, true);
      break;
    }
    case ActorKind::kWalker:
      b.box(-0.5, 0.5, -0.72, 0.72, 0.0, 0.47, kTrousers);
      b.box(-0.62, 0.62, -1, 1, 0.47, 0.85, body);
      b.box(-0.45, 0.45, -0.5, 0.5, 0.86, 1.0, kSkin);
      break;
    case ActorKind::kAmbulance:
      b.van_shape(a, kWhite, 0.9);
      b.band(-1, 1, 0.4, 0.52, kEmergencyRed);
      b.light_bar(a, time_s, 0.05, 0.33, 0.9, 1.0, kSirenRed, kSirenWhite);
      break;
    case ActorKind::kPolice:
      b.wheels({-0.64, 0.66}, 0.33);
      b.box(-1, 1, -0.97, 0.97, 0.14, 0.6, kPoliceBlue);
      b.band(-0.5, 0.42, 0.22, 0.56, kWhite, 0.02, kLeft | kRight);  // white doors
      b.tapered(-0.62, 0.34, -0.94, 0.94, 0.6, -0.45, 0.06, -0.8, 0.8, 0.86, kWhite, kGlass, kGlass, kGlass);
      b.head_and_tail_lights(a, 0.36, 0.48);
      b.light_bar(a, time_s, -0.3, -0.02, 0.86, 1.0, kSirenRed, kSirenBlue);
      break;
    case ActorKind::kFiretruck:
      b.wheels({-0.72, -0.48, 0.76}, 0.5);
      b.box(0.6, 1, -0.97, 0.97, 0.12, 0.5, kFireRed);
      b.tapered(0.6, 1, -0.97, 0.97, 0.5, 0.6, 0.93, -0.95, 0.95, 0.76, kFireRed, kGlass, kFireRed, kFireRed);
      b.box(-1, 0.58, -0.97, 0.97, 0.12, 0.8, kFireRed);
      b.band(-1, 0.58, 0.28, 0.35, kWhite, 0.02, kLeft | kRight | kBack);
      b.box(-0.95, 0.45, -0.4, 0.4, 0.8, 0.9, kCargo);  // ladder
      b.light_bar(a, time_s, 0.68, 0.9, 0.76, 0.86, kSirenRed, kSirenWhite);
      b.head_and_tail_lights(a, 0.16, 0.26);
      break;
    case ActorKind::kCone:
      b.box(-1, 1, -1, 1, 0.0, 0.07, kOrange * 0.7f);
      b.tapered(-0.72, 0.72, -0.72, 0.72, 0.07, -0.14, 0.14, -0.14, 0.14, 1.0, kOrange, kOrange, kOrange, kOrange);
      {
        // white band hugging the taper between heights 0.45 and 0.65
        auto w = [](double z) { return 0.72 - (0.72 - 0.14) * (z - 0.07) / 0.93 + 0.03; };
        b.tapered(-w(0.45), w(0.45), -w(0.45), w(0.45), 0.45, -w(0.65), w(0.65), -w(0.65), w(0.65), 0.65, kWhite,
                  kWhite, kWhite, kWhite, kSides);
      }
      break;
    case ActorKind::kConstructionSign:
      b.box(-0.3, 0.3, -0.95, -0.75, 0.0, 0.4, kDark);
      b.box(-0.3, 0.3, 0.75, 0.95, 0.0, 0.4, kDark);
      b.box(-1, 1, -1, 1, 0.38, 1.0, Bgr{10, 160, 255});
      b.band(-1, 1, 0.6, 0.74, kDark, 0.01);
      break;
    case ActorKind::kAccidentSign:
      b.tapered(-1, 1, -1, 1, 0.0, -1, 1, -0.08, 0.08, 1.0, kEmergencyRed, kEmergencyRed, kEmergencyRed,
                kEmergencyRed);
      break;
    case ActorKind::kDebris:
      b.box(-1, 0.2, -1, 0.3, 0.0, 0.6, Bgr{70, 88, 108});
      b.box(-0.1, 1, -0.4, 1, 0.0, 1.0, Bgr{60, 70, 80});
      break;
  }
}

void build_traffic_light_model(const TrafficLightHead& light, double ground_z_local, double mpp,
                               std::vector<LocalFace>& out) {
  // Head 0.36 x 0.44 x 1.1 m, lamps 0.26 m (grown to >= ~2.5 px far away).
  constexpr double hx = 0.18, hy = 0.22, hz = 0.55;
  const Bgr housing{40, 42, 44};
  add_part(out, Part{-hx, hx, -hy, hy, -hz, -hx, hx, -hy, hy, hz, housing, housing, housing, housing, false,
                     kTop | kBottom | kSides});
  if (ground_z_local < -hz - 0.05) {
    const Bgr pole{85, 88, 90};
    add_part(out, Part{-0.07, 0.07, -0.07, 0.07, ground_z_local, -0.07, 0.07, -0.07, 0.07, -hz, pole, pole, pole,
                       pole, false, kSides});
  }
  const double hs = std::max(0.13, 1.25 * mpp);
  const double zc[3] = {0.35, 0.0, -0.35};
  const Bgr lit[3] = {Bgr{50, 50, 255}, Bgr{30, 210, 255}, Bgr{110, 255, 60}};
  const int on = light.state == dataset::TrafficLightState::kRed      ? 0
                 : light.state == dataset::TrafficLightState::kYellow ? 1
                 : light.state == dataset::TrafficLightState::kGreen  ? 2
                                                                      : -1;
  for (int i = 0; i < 3; ++i) {
    const bool is_on = i == on;
    const double x1 = hx + (is_on ? 0.04 : 0.02);  // the lit lamp wins where grown lamps overlap
    const Bgr c = is_on ? lit[i] : lit[i] * 0.22f;
    add_part(out, Part{hx, x1, -hs, hs, zc[i] - hs, hx, x1, -hs, hs, zc[i] + hs, c, c, c, c, is_on,
                       kTop | kBottom | kSides});
  }
}

void build_stop_sign_model(std::vector<LocalFace>& out) {
  const Bgr post{150, 150, 150};
  add_part(out, Part{-0.04, 0.04, -0.04, 0.04, 0.0, -0.04, 0.04, -0.04, 0.04, 1.95, post, post, post, post, false,
                     kTop | kSides});
  auto octagon = [&](double x, double r, V3 normal, Bgr c) {
    LocalFace f;
    f.n = 8;
    for (int k = 0; k < 8; ++k) {
      const double ang = (22.5 + 45.0 * k) * kDeg;
      f.p[static_cast<std::size_t>(k)] = V3(x, r * std::cos(ang), 2.2 + r * std::sin(ang));
    }
    f.normal = normal;
    f.colour = c;
    out.push_back(f);
  };
  octagon(0.05, 0.4, V3::UnitX(), kWhite);
  octagon(0.06, 0.35, V3::UnitX(), Bgr{36, 30, 200});
  octagon(0.04, 0.4, -V3::UnitX(), Bgr{130, 130, 130});
}

}  // namespace dmoe::synth::render_detail
