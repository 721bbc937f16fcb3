#include "scenes/head_shape.h"
#include "core/math.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "scenes/head_parts.h"

namespace mien::scenes {

namespace {

float smin(float a, float b, float k) {
  const float h = std::max(k - std::fabs(a - b), 0.f) / k;
  return std::min(a, b) - h * h * k * 0.25f;
}
float smax(float a, float b, float k) { return -smin(-a, -b, k); }

// Approximate distance to an axis-aligned ellipsoid (bound-corrected ratio form).
float ellipsoid(const glm::vec3& p, const glm::vec3& c, const glm::vec3& r) {
  const glm::vec3 q = p - c;
  const float k0 = glm::length(q / r);
  const float k1 = glm::length(q / (r * r));
  if (k1 < 1e-6f) return -std::min({r.x, r.y, r.z});
  return k0 * (k0 - 1.f) / k1;
}

float sphere(const glm::vec3& p, const glm::vec3& c, float r) { return glm::length(p - c) - r; }

// Superellipsoid with exponent e, scaled to roughly millimetres by the mean radius.
float superellipsoid(const glm::vec3& p, const glm::vec3& c, const glm::vec3& r, float e) {
  const glm::vec3 q = glm::abs((p - c) / r);
  const float s = std::pow(std::pow(q.x, e) + std::pow(q.y, e) + std::pow(q.z, e), 1.f / e);
  return (s - 1.f) * (r.x + r.y + r.z) / 3.f;
}

// Round cone (capsule with radii r0 at a and r1 at b).
float round_cone(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, float r0, float r1) {
  const glm::vec3 ab = b - a;
  const float t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.f, 1.f);
  return glm::length(p - (a + t * ab)) - (r0 + t * (r1 - r0));
}

// Approximate distance to the ellipse (x/a)^2 + (z/c)^2 = 1 in the plane.
float ellipse2(float x, float z, float a, float c) {
  const float k0 = std::sqrt(x * x / (a * a) + z * z / (c * c));
  const float k1 = std::sqrt(x * x / (a * a * a * a) + z * z / (c * c * c * c));
  if (k1 < 1e-6f) return -std::min(a, c);
  return k0 * (k0 - 1.f) / k1;
}

// The lips' fullness and vermilion over their young size: from 1 at 30 to 0.75 at 80.
float lip_thinning(float age) { return 1.f - 0.25f * std::clamp((age - 30.f) / 50.f, 0.f, 1.f); }

}  // namespace

HeadLayout head_layout(const HeadMeasures& m, const surface::HeadParams& params, const HeadSculpt& sculpt) {
  HeadLayout L{};
  L.sculpt = sculpt;
  L.age = params.age;
  L.sex = params.sex;
  L.y_nasion = 9.f;
  L.y_subnasale = L.y_nasion - m.nasion_subnasale;
  L.y_stomion = L.y_subnasale - m.subnasale_stomion;
  L.y_menton = L.y_subnasale - m.subnasale_menton;
  L.y_hairline = L.y_nasion + m.hairline_nasion;
  L.y_vertex = L.y_hairline + 36.f;
  L.y_brow_ridge = L.y_nasion + sculpt.brow_height;
  L.y_neck_cut = L.y_menton - m.menton_suprasternale;  // the cut: the neck's root, level with the suprasternale
  L.eye_inner_x = m.inner_eye_distance * 0.5f;
  L.eye_outer_x = m.outer_eye_distance * 0.5f;
  L.z_face = 93.f;
  L.eye_center = {0.5f * (L.eye_inner_x + L.eye_outer_x) - 0.5f, 0.5f,
                  L.z_face + 3.f - 11.f - L.lid_radius + sculpt.eye_forward};
  L.mrd1 = m.mrd1;
  L.mrd2 = m.mrd2;
  L.lid_crease = m.lid_crease;
  L.brow_limbus = m.brow_limbus;
  L.brow_peak = m.brow_peak;
  L.iris_r = iris_radius(L.eye_radius);
  // The eyebrow band (brow_band()) is placed so its lower edge at the mid-pupil line lies
  // brow_limbus above the lower limbus.
  {
    L.y_brow = 0.f;
    const BrowBand b = brow_band(L, L.eye_center.x);
    L.y_brow = L.eye_center.y - L.iris_r + L.brow_limbus + b.half - b.centre;
  }
  L.nose_half_width = m.nose_width * 0.5f;
  L.mouth_half_width = m.mouth_width * 0.5f;
  L.cheek_half_width = m.bizygomatic * 0.5f;
  L.jaw_half_width = m.bigonial * 0.5f;
  L.head_half_breadth = m.head_breadth * 0.5f;
  L.neck_half_width = m.neck_width * 0.5f;
  L.tip_protrusion = m.tip_protrusion;
  L.columella_width = m.columella_width;
  L.columella_length = m.columella_length;
  L.alar_thickness = m.alar_thickness;
  L.vermilion_upper = m.upper_vermilion;
  L.vermilion_lower = m.lower_vermilion;
  L.philtrum_half_width = 0.5f * m.philtrum_width;
  {
    // The muzzle's midline front at the subnasale (profile u = 0), which the nose base meets.
    const auto& rows = sculpt.profile;
    float dz = rows.front().dz;
    for (size_t k = 1; k < rows.size(); ++k)
      if (rows[k - 1].u <= 0.f && rows[k].u >= 0.f) {
        const float t = (0.f - rows[k - 1].u) / std::max(1e-6f, rows[k].u - rows[k - 1].u);
        dz = rows[k - 1].dz + t * (rows[k].dz - rows[k - 1].dz);
      }
    L.z_subnasale = L.z_face + dz;
  }
  L.ear_length = m.ear_length;
  L.ear_width = m.ear_width;
  // head_length is folded into the cranium primitive below
  return L;
}

BrowBand brow_band(const HeadLayout& L, float ax) {
  // The eyebrow seen from the front (Roth & Metzinger 2003; Sclafani & Jung 2010; anthropometry
  // brow_peak): the head starts over the inner canthus, the lower border rises to the peak
  // (brow_peak of the eye width out from the inner canthus, between the lateral limbus and the
  // lateral canthus) and falls from there to the tail, which ends beyond the lateral canthus no
  // lower than the head (brow_tail_rise over it). The head is the thickest part; the band thins
  // toward the peak and more toward the tail. y_brow is the head's centre line.
  const HeadSculpt& S = L.sculpt;
  const float ew = L.eye_outer_x - L.eye_inner_x;
  const float x0 = L.eye_inner_x - 3.f, xp = L.eye_inner_x + L.brow_peak * ew, x1 = L.eye_outer_x + 7.f;
  const float h0 = S.brow_thickness, hp = 0.8f * S.brow_thickness, h1 = 0.42f * S.brow_thickness;
  BrowBand b;
  b.t = (ax - x0) / (x1 - x0);
  float lower, half;  // lower border over the head's lower border, and half-height
  if (ax <= xp) {
    const float u = std::clamp((ax - x0) / (xp - x0), 0.f, 1.f);
    lower = S.brow_arch * std::sin(0.5f * 3.14159265f * u);
    half = h0 + (hp - h0) * u;
  } else {
    const float u = std::clamp((ax - xp) / (x1 - xp), 0.f, 1.f);
    lower = S.brow_tail_rise + (S.brow_arch - S.brow_tail_rise) * std::cos(0.5f * 3.14159265f * u);
    half = hp + (h1 - hp) * u;
  }
  b.half = half;
  b.centre = L.y_brow - h0 + lower + half;
  return b;
}

float vermilion_border(const HeadLayout& L, float ax, bool upper) {
  const float thin = lip_thinning(L.age);
  const float taper = std::sqrt(std::max(0.f, 1.f - std::pow(ax / (L.mouth_half_width - 1.f), 2.f)));
  if (!upper) return L.vermilion_lower * thin * taper;
  // The bow: a V-shaped dip between the peaks (the border runs straight up from the dip to each
  // peak), then a gentle fall lateral of the peaks.
  const float xp = L.philtrum_half_width, u = ax / xp;
  const float bow = u < 1.f ? u : std::exp(-std::pow((ax - xp) / (1.2f * xp), 2.f));
  return (L.vermilion_upper + L.sculpt.cupid_bow * bow) * thin * taper;
}

Nostril nostril_of(const HeadLayout& L) {
  // It lies alongside the columella (so its length along the midline is the columella's), from
  // just in front of the nostril sill, its medial edge at the columella's side.
  Nostril n;
  const float beta = L.sculpt.nostril_axis * kDeg;
  n.axis = {-std::sin(beta), std::cos(beta)};
  n.across = {-std::cos(beta), -std::sin(beta)};
  n.taper = L.sculpt.nostril_taper;
  const float x0 = 0.5f * L.columella_width - L.sculpt.nostril_cage;
  n.length = L.columella_length / std::cos(beta);
  n.width = n.length / L.sculpt.nostril_ratio;
  // An ellipse of this size leaning by beta spans 2 sqrt((l/2 sin)^2 + (w/2 cos)^2) in x; its
  // medial edge lies beside the columella.
  const float half_x = std::hypot(0.5f * n.length * std::sin(beta), 0.5f * n.width * std::cos(beta));
  n.centre = {x0 + half_x, L.z_subnasale + 2.f + 0.45f * L.columella_length};
  n.y = L.y_subnasale + 1.f;
  return n;
}

float ala_radius(const HeadLayout& L) { return 0.5f * (L.alar_thickness + 5.f); }

glm::vec2 Nostril::rim(float t) const {
  return centre + axis * (0.5f * length * std::cos(t)) + across * (0.5f * width * std::sin(t) * (1.f - taper * std::cos(t)));
}

ProfileRow HeadShape::profile_at(float y) const {
  const auto& rows = L_.sculpt.profile;
  const float u = (L_.y_subnasale - y) / (L_.y_subnasale - L_.y_menton);
  if (u <= rows.front().u) return rows.front();
  if (u >= rows.back().u) return rows.back();
  size_t k = 1;
  while (rows[k].u < u) ++k;
  const ProfileRow& a = rows[k - 1];
  const ProfileRow& b = rows[k];
  const float t = (u - a.u) / (b.u - a.u);
  return {u, a.dz + t * (b.dz - a.dz), a.arch + t * (b.arch - a.arch)};
}

float HeadShape::muzzle_front(float x, float y) const {
  const ProfileRow r = profile_at(y);
  const float c = r.arch * r.arch / L_.sculpt.arch_radius;
  const float q = std::max(0.f, 1.f - x * x / (r.arch * r.arch));
  return L_.z_face + r.dz - c + c * std::sqrt(q);
}

float HeadShape::muzzle(const glm::vec3& P) const {
  const HeadLayout& L = L_;
  const HeadSculpt& S = L.sculpt;
  const glm::vec3 p{std::fabs(P.x), P.y, P.z};
  const ProfileRow r = profile_at(p.y);
  const float zf = L.z_face + r.dz;
  const float c = r.arch * r.arch / S.arch_radius;
  float f = ellipse2(p.x, p.z - (zf - c), r.arch, c);
  f = smax(f, p.y - (L.y_subnasale + 4.f), 5.f);
  return smax(f, (L.y_menton - 10.f) - p.y, 6.f);
}

float HeadShape::lips(const glm::vec3& P) const {
  const HeadLayout& L = L_;
  const HeadSculpt& S = L.sculpt;
  const glm::vec3 p{std::fabs(P.x), P.y, P.z};
  const float thin = lip_thinning(L.age);
  // Each lip: an ellipsoid bent along the dental arch (its front follows the muzzle's curve, so
  // the corners sink back into the modiolus), as tall as its vermilion on each column, so the
  // vermilion border lies on the same latitude of it everywhere: the upper lip's border a little
  // above its most forward line (the red rolls from facing forward and up at the border to facing
  // down at the lip line), the lower lip's below it. Both overlap the lip line by 1.2 mm (the lips
  // meet). The upper lip carries a small tubercle at the midline.
  auto lip = [&](float half_w, float cy, float h, float depth, float forward, float bump, float back) {
    const float t = p.x / half_w;
    const float zc = muzzle_front(std::min(p.x, half_w), cy) + forward + bump - depth - back;
    const glm::vec3 q{t, (p.y - cy) / h, (p.z - zc) / depth};
    const glm::vec3 q2{t / half_w, (p.y - cy) / (h * h), (p.z - zc) / (depth * depth)};
    const float k0 = glm::length(q), k1 = glm::length(q2);
    if (k1 < 1e-6f) return -std::min(h, depth);
    return k0 * (k0 - 1.f) / k1;
  };
  const float overlap = 1.2f;
  const float bu = vermilion_border(L, p.x, true), bu0 = vermilion_border(L, 0.f, true);
  const float hu = std::max(0.5f, S.upper_lip_height * thin * (bu + overlap) / (bu0 + overlap));
  // Above the border the upper lip's skin leans back toward the nose base (a smooth ramp).
  const float above = std::max(0.f, p.y - (L.y_stomion + bu));
  const float upper = lip(L.mouth_half_width + 1.f, L.y_stomion - overlap + hu, hu, S.upper_lip_depth, S.upper_lip_forward * thin,
                          0.6f * std::exp(-std::pow(p.x / 5.f, 2.f)), S.upper_lip_lean * above * above / (above + 3.f));
  const float bl = vermilion_border(L, p.x, false), bl0 = vermilion_border(L, 0.f, false);
  const float hl = std::max(0.5f, S.lower_lip_height * thin * (bl + overlap) / (bl0 + overlap));
  const float lower = lip(L.mouth_half_width - 1.f, L.y_stomion + overlap - hl, hl, S.lower_lip_depth, S.lower_lip_forward * thin, 0.f, 0.f);
  return std::min(upper, lower);
}

float HeadShape::perioral(const glm::vec3& P) const {
  const HeadLayout& L = L_;
  const HeadSculpt& S = L.sculpt;
  const glm::vec3 p{std::fabs(P.x), P.y, P.z};
  if (p.z < L.z_face - 25.f) return 0.f;
  float d = 0.f;
  // Philtrum: two columns running up from the cupid's bow's peaks, converging to the columella's
  // sides under the nose, with the groove between them ending in the bow's dip.
  {
    const float yb = L.y_stomion + vermilion_border(L, 0.f, true), yt = L.y_subnasale;
    if (p.x < 14.f && p.y > yb - 2.f && p.y < yt + 1.f) {
      const float t = std::clamp((p.y - yb) / (yt - yb), 0.f, 1.f);
      const float xc = L.philtrum_half_width + t * (0.5f * L.columella_width + 0.5f - L.philtrum_half_width);
      const float w = smoothstep(yb - 1.5f, yb + 1.f, p.y) * (1.f - smoothstep(yt - 6.f, yt - 2.f, p.y));
      d += S.philtrum_depth * w * (std::exp(-std::pow(p.x / (0.55f * xc), 2.f)) - 0.6f * std::exp(-std::pow((p.x - xc) / 1.8f, 2.f)));
    }
  }
  // The corners of the mouth sink into the modiolus (the knot of muscle lateral of each
  // commissure): a pit at the commissure.
  d += S.commissure_tuck * std::exp(-(std::pow((p.x - (L.mouth_half_width + 0.5f)) / 3.5f, 2.f) + std::pow((p.y - L.y_stomion) / 3.f, 2.f)));
  return d;
}

float HeadShape::field(const glm::vec3& P) const {
  const HeadLayout& L = L_;
  const HeadSculpt& S = L.sculpt;
  // Everything but the neck is mirror symmetric; evaluate the left side.
  const glm::vec3 p{std::fabs(P.x), P.y, P.z};
  const float aged = std::clamp((L.age - 30.f) / 50.f, 0.f, 1.f);
  const float male = L.sex;

  // Cranium: a superellipsoid, flatter than a sphere (steep forehead, flat top).
  const float cr_rz = 95.f, cr_ry = L.y_vertex - 30.f;
  float f = superellipsoid(p, {0.f, 30.f, L.z_face - 3.f - cr_rz}, {L.head_half_breadth + S.cranium_breadth_offset, cr_ry, cr_rz}, 2.3f);
  // Face block (maxilla), narrowing under the cheekbones so the lower cheeks do not puff out.
  {
    const float rx = L.cheek_half_width - 5.f - S.cheek_hollow * (1.f - smoothstep(L.y_stomion - 5.f, L.y_subnasale + 5.f, p.y));
    f = smin(f, ellipsoid(p, {0.f, L.y_subnasale + 3.f, 30.f}, {rx, 52.f, 62.f}), 14.f);
  }
  // Mandible: wide at the gonion, tapering toward the chin (the jaw line reads as a V/U).
  {
    const float y_gonion = L.y_stomion - 16.f;
    const float taper = S.jaw_taper + (1.f - S.jaw_taper) * smoothstep(L.y_menton, y_gonion, p.y);
    const glm::vec3 q{p.x / taper, p.y, p.z};
    // Ramus back border at jaw_back (z), lower border down to the menton; the exponent squares
    // the corner between them into the gonial angle.
    const float rz = 0.5f * (L.z_face - 15.f - S.jaw_back), cz = S.jaw_back + rz;
    f = smin(f, superellipsoid(q, {0.f, L.y_stomion - 10.f, cz}, {L.jaw_half_width - 1.f, 44.f, rz}, S.jaw_square), 10.f);
  }
  // The muzzle over the dental arch carries the lower-face profile (lips, sulcus, chin).
  f = smin(f, muzzle(P), S.muzzle_blend);
  // Neck: an elliptic cylinder that fades out inside the head and widens toward the shoulders.
  // In front it fades out under the chin, inside the jaw. Over the ramus (from 34 to 14 mm in front
  // of its back border) it rises behind the jaw to the skull base, and the nape, filled by the
  // trapezius, splenius and semispinalis up to the nuchal lines, stands further back as it rises
  // to the occiput: no notch under the skull, behind the jaw or under the ear.
  {
    const float flare = S.neck_flare * smoothstep(L.y_menton - 10.f, L.y_neck_cut, p.y);
    const float rx = L.neck_half_width + flare, cz = -16.f - 0.3f * flare;
    float rz = 54.f + 0.5f * flare;
    if (p.z < cz) rz += S.nape_depth * smoothstep(L.y_menton, L.y_menton + S.neck_rise, p.y);
    float n = (std::sqrt(p.x * p.x / (rx * rx) + (p.z - cz) * (p.z - cz) / (rz * rz)) - 1.f) * rz;
    const float behind = smoothstep(S.jaw_back + 34.f, S.jaw_back + 14.f, p.z);
    const float y_fade = L.y_menton + S.neck_fade + (S.neck_rise - S.neck_fade) * behind;
    n += std::max(0.f, p.y - y_fade) * 1.2f;
    f = smin(f, n, 14.f);
  }
  // Malar and buccal soft tissue: the young cheek is convex from under the cheekbone down to the
  // jaw line (no hollow below the zygoma), a soft mass over the buccal space beside the mouth.
  if (S.cheek_fullness > 0.f) {
    const float a = 44.f * 3.14159265f / 180.f, rc = 78.f - S.cheek_fullness;
    f = smin(f, ellipsoid(p, {rc * std::sin(a), L.y_stomion + 22.f, 5.f + rc * std::cos(a)}, {S.cheek_fullness, 30.f, S.cheek_fullness}), 14.f);
  }
  // Cheekbones, sagging a little with age. (Jowls are soft tissue sliding down over the jaw line:
  // scenes/head/ageing.tsv, not a swelling here.)
  f = smin(f, ellipsoid(p, {L.cheek_half_width - 17.f, -16.f - 3.f * aged, 50.f}, {15.f, 10.f, S.cheekbone_depth}), S.cheekbone_blend);
  // Brow ridges and glabella.
  f = smin(f, ellipsoid(p, {L.eye_center.x - 1.f, L.y_brow_ridge - 1.5f - 1.5f * aged, L.z_face - 12.f},
                        {22.f, 7.f, S.brow_depth + 1.5f * male}), 10.f);
  f = smin(f, ellipsoid(p, {0.f, L.y_nasion + S.glabella_height, L.z_face - 5.f}, {12.f, 10.f, 8.f}), 6.f);
  // Nose: the dorsum and side walls down from the nasion (part of the face), then the nose base
  // as its own body — the tip lobule (sn-prn = tip_protrusion in front of the subnasale), the
  // columella, the floor over the nostrils, and the alae (each as wide as nose_half_width, its
  // base sitting on the lip) — joined to the face with a tight blend and the alar-facial groove
  // round the ala's base where the two meet. The nostrils are openings of the cage
  // (head_generator), not carved here.
  const float y_sn = L.y_subnasale, z_sn = L.z_subnasale, z_prn = z_sn + S.subnasale_fill + L.tip_protrusion;
  const float y_tip = y_sn + 8.f, al = L.nose_half_width;
  f = smin(f, round_cone(p, {0.f, L.y_nasion - 4.f, L.z_face - 7.f}, {0.f, y_sn + 8.f, L.z_face + 3.f}, 5.f, 7.f), 6.f);
  f = smin(f, round_cone(p, {0.f, L.y_nasion - 3.f, L.z_face - 5.f}, {0.f, y_tip + 4.f, z_prn - 6.f}, 4.5f, 5.5f), 5.f);
  // The sidewalls: from beside the bony dorsum down and out to the alae, so the nose widens as a
  // pyramid to its base instead of a ridge standing over a wide base.
  f = smin(f, round_cone(p, {3.5f, L.y_nasion - 14.f, L.z_face - 6.f}, {0.6f * al, y_sn + ala_radius(L) + 3.f, z_sn + 1.f}, 3.5f, 5.f), 6.f);
  // The lobule: the domes side by side, wider than high (the tip's width is about half the alar base's).
  float nose = ellipsoid(p, {0.f, y_tip, z_prn - 7.f}, {0.45f * al, 7.f, 7.f});
  nose = smin(nose, round_cone(p, {0.f, y_sn + 0.5f + 0.5f * L.columella_width, z_sn + 1.f}, {0.f, y_tip - 2.f, z_prn - 5.f},
                               0.5f * L.columella_width, 0.5f * L.columella_width + 0.5f), 2.f);
  nose = smin(nose, ellipsoid(p, {0.f, y_sn + 6.f, z_sn + 7.5f}, {0.6f * al, 5.f, 8.5f}), 3.f);
  // The ala: a rounded wing of its own on each side (its wall over the nostril alar_thickness, its
  // widest point alare at nose_half_width), running from its base by the cheek forward to the tip,
  // joined to the lobule and floor in a tight blend so the alar crease reads above it.
  const float ra = ala_radius(L);
  // (its implicit face stands alar_cage beyond: subdivision draws the cage's wing in)
  const float ala = round_cone(p, {al + S.alar_cage - ra, y_sn + ra, z_sn + 2.5f}, {0.45f * al, y_sn + ra, z_prn - 6.f}, ra, 0.75f * ra);
  {
    const float rest = nose;
    nose = smin(nose, ala, 1.5f);
    // The alar crease: where the ala's upper border meets the sidewall and lobule.
    if (S.supra_alar_depth > 0.f && p.y > y_sn + ra)
      nose += S.supra_alar_depth * smoothstep(y_sn + ra, y_sn + 1.6f * ra, p.y) * std::exp(-std::pow(ala / 1.2f, 2.f)) * std::exp(-std::pow(rest / 1.2f, 2.f));
  }
  {
    const float face = f;
    f = smin(f, nose, 2.f);
    // The alar-facial groove: where the ala's surface meets the cheek and lip, lateral and behind.
    const float w = smoothstep(0.4f * al, 0.7f * al, p.x) * (1.f - smoothstep(y_sn + 10.f, y_sn + 16.f, p.y));
    if (w > 0.f && S.alar_crease_depth > 0.f)
      f += S.alar_crease_depth * w * std::exp(-std::pow(nose / 1.5f, 2.f)) * std::exp(-std::pow(face / 1.5f, 2.f));
  }
  // Lips, thinning with age. (The ears are rigid parts standing off the side: scenes/head_ear.)
  f = smin(f, lips(P), 3.f);
  f += perioral(P);  // philtrum and commissures, carved into the lips' blend
  // Orbits carved, then the lids over the eyeball.
  const glm::vec3 ec = L.eye_center;
  f = smax(f, -ellipsoid(p, {ec.x, ec.y + 1.f, ec.z + 14.f}, {19.f, 14.f, 10.f}), 6.f);
  f = smin(f, sphere(p, ec, L.lid_radius), 7.f);
  // The lid-cheek junction: the soft tissue over the lower orbital rim fills the carve below the
  // lower lid, so the skin there faces forward rather than down into a trough (head_sculpt.h
  // infraorbital_fill).
  if (S.infraorbital_fill > 0.f)
    f = smin(f, ellipsoid(p, {ec.x, ec.y - 19.f, ec.z}, {13.f, 10.f, S.infraorbital_fill}), 8.f);
  // Upper-lid crease: a soft sulcus lid_crease above the upper margin, fading toward the corners.
  {
    const float ex = 0.5f * (L.eye_inner_x + L.eye_outer_x), ea = 0.5f * (L.eye_outer_x - L.eye_inner_x);
    const float c = (p.x - ex) / (1.05f * ea);
    if (std::fabs(c) < 1.f && p.z > ec.z && S.lid_crease_depth > 0.f) {
      const float q = 1.f - c * c;
      const float y_cr = ec.y + 1.2f * c + (L.mrd1 + L.lid_crease) * (1.f - 0.12f * c) * std::pow(q, 0.35f);
      f += S.lid_crease_depth * q * std::exp(-std::pow((p.y - y_cr) / 1.8f, 2.f));
    }
  }
  return f;
}

glm::vec3 HeadShape::hit_from(const glm::vec3& o, const glm::vec3& dir, float start) const {
  const glm::vec3 d = glm::normalize(dir);
  float t0 = 0.f, t1 = 0.f;
  for (float t = start; t < 600.f; t += 1.5f) {
    if (field(o + t * d) > 0.f) { t1 = t; break; }
    t0 = t;
  }
  if (t1 == 0.f) return o + 600.f * d;
  for (int i = 0; i < 30; ++i) {
    const float tm = 0.5f * (t0 + t1);
    (field(o + tm * d) > 0.f ? t1 : t0) = tm;
  }
  return o + 0.5f * (t0 + t1) * d;
}

glm::vec3 HeadShape::project(const glm::vec3& p0) const {
  glm::vec3 p = p0;
  for (int it = 0; it < 16; ++it) {
    const float f = field(p);
    if (std::fabs(f) < 1e-4f) break;
    const glm::vec3 grad = gradient(p);
    const float g2 = glm::dot(grad, grad);
    if (g2 < 1e-8f) break;
    glm::vec3 step = -f * grad / g2;
    if (const float len = glm::length(step); len > 2.f) step *= 2.f / len;
    p += step;
  }
  return p;
}

glm::vec3 HeadShape::gradient(const glm::vec3& p) const {
  const float h = 0.15f;  // central differences
  return glm::vec3{field(p + glm::vec3(h, 0.f, 0.f)) - field(p - glm::vec3(h, 0.f, 0.f)),
                   field(p + glm::vec3(0.f, h, 0.f)) - field(p - glm::vec3(0.f, h, 0.f)),
                   field(p + glm::vec3(0.f, 0.f, h)) - field(p - glm::vec3(0.f, 0.f, h))} /
         (2.f * h);
}

glm::vec3 HeadShape::normal(const glm::vec3& p) const {
  const glm::vec3 g = gradient(p);
  const float len = glm::length(g);
  return len > 1e-8f ? g / len : glm::vec3(0.f, 0.f, 1.f);
}

glm::vec3 HeadShape::hit(const glm::vec3& dir) const { return hit_from(origin(), dir, 2.f); }

glm::vec3 HeadShape::hit_angles(float theta, float phi) const {
  return hit({std::cos(phi) * std::sin(theta), std::sin(phi), std::cos(phi) * std::cos(theta)});
}

glm::vec2 HeadShape::angles_of(const glm::vec3& p) const {
  const glm::vec3 d = p - origin();
  return {std::atan2(d.x, d.z), std::atan2(d.y, std::sqrt(d.x * d.x + d.z * d.z))};
}

}  // namespace mien::scenes
