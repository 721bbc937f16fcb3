#include "render/materials.h"

// GCC 12 reports a false -Wrestrict inside std::string concatenation inlined from InputError
// (GCC bug 105329); nothing here overlaps.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/math.h"
#include "core/text.h"
#include "core/files.h"
#include "render/noise.h"
#include "surface/head_model.h"

namespace mien::render {

glm::vec3 srgb_to_acescg(glm::vec3 c) {
  return {0.613097f * c.r + 0.339523f * c.g + 0.047379f * c.b,
          0.070194f * c.r + 0.916354f * c.g + 0.013452f * c.b,
          0.020616f * c.r + 0.109570f * c.g + 0.869815f * c.b};
}

// ---------------------------------------------------------------------------------------------
// Skin chromophores (Jacques 2013 "Optical properties of biological tissues: a review";
// Prahl's haemoglobin molar extinction tables), per wavelength band.
namespace {
struct Band { float lambda_nm, hbo2, hb; };  // molar extinction, cm^-1 / M
constexpr Band kRed[] = {{600, 3200.f, 14677.2f}, {630, 700.f, 5000.f}, {660, 319.6f, 3226.56f}, {690, 292.f, 1900.f}};
constexpr Band kGreen[] = {{510, 20035.2f, 25773.6f}, {540, 53236.f, 46592.f}, {570, 44496.f, 45072.f}};
constexpr Band kBlue[] = {{450, 62816.f, 103292.f}, {470, 33209.2f, 16156.4f}, {490, 23684.4f, 16684.f}};

// Diffuse reflectance of a semi-infinite scattering medium with reduced albedo a', index
// mismatch A (Jensen et al. 2001, total diffuse reflectance of the dipole).
float dipole_rd(float a) {
  constexpr float kA = 2.57f;  // (1 + Fdr) / (1 - Fdr) for n = 1.4
  const float s = std::sqrt(3.f * (1.f - a));
  return 0.5f * a * (1.f + std::exp(-4.f / 3.f * kA * s)) * std::exp(-s);
}

template <size_t N>
float band_reflectance(const Band (&bands)[N], float melanin, float blood, float epidermis_cm) {
  float sum = 0.f;
  for (const Band& b : bands) {
    const float l = b.lambda_nm;
    const float mua_base = 0.244f + 85.3f * std::exp(-(l - 154.f) / 66.2f);
    const float mua_mel = 1.70e12f * std::pow(l, -3.48f);
    const float mua_blood = (0.75f * b.hbo2 + 0.25f * b.hb) * 5.356e-3f;  // 150 g/L, 75 % SO2
    const float mus_p = 46.f * std::pow(l / 500.f, -1.421f);            // dermis, cm^-1
    const float t_epi = std::exp(-(melanin * mua_mel + (1.f - melanin) * mua_base) * 2.f * epidermis_cm);
    const float mua = blood * mua_blood + (1.f - blood) * mua_base;
    sum += t_epi * dipole_rd(mus_p / (mus_p + mua));
  }
  return sum / static_cast<float>(N);
}
}  // namespace

glm::vec3 skin_albedo(float melanin, float haemoglobin, float epidermis_mm) {
  melanin = std::clamp(melanin, 0.f, 1.f);
  haemoglobin = std::clamp(haemoglobin, 0.f, 1.f);
  const float d = std::max(0.f, epidermis_mm) * 0.1f;
  return glm::clamp(srgb_to_acescg({band_reflectance(kRed, melanin, haemoglobin, d),
                                    band_reflectance(kGreen, melanin, haemoglobin, d),
                                    band_reflectance(kBlue, melanin, haemoglobin, d)}),
                    glm::vec3(0.f), glm::vec3(0.99f));
}

// ---------------------------------------------------------------------------------------------
// Loading.
namespace {
using nlohmann::json;

int line_of_offset(const std::string& text, size_t offset) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(std::min(offset, text.size())), '\n'));
}

// Finds the line of the first occurrence of "key" (good enough to point a user at the spot).
int line_of_key(const std::string& text, const std::string& key) {
  const size_t at = text.find("\"" + key + "\"");
  return at == std::string::npos ? 0 : line_of_offset(text, at);
}

}  // namespace

void load_materials(const std::filesystem::path& file, MaterialTable* table, SkinParams* skin) {
  const std::string text = read_text_file(file);
  const std::string fname = file.string();
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    const TextPosition at = position_of(text, e.byte > 0 ? e.byte - 1 : 0);
    throw InputError(fname, at.line, "malformed JSON", at.column);
  } catch (const json::exception& e) {
    // A number the reader cannot hold ("number overflow parsing '1e400'"): point at the literal.
    const std::string what = e.what();
    const size_t q = what.find('\''), q2 = q == std::string::npos ? q : what.find('\'', q + 1);
    const std::string literal = q2 == std::string::npos ? std::string() : what.substr(q + 1, q2 - q - 1);
    const size_t off = literal.empty() ? std::string::npos : text.find(literal);
    if (off == std::string::npos) throw InputError(fname, 0, "malformed JSON (a number out of range)");
    const TextPosition at = position_of(text, off);
    throw InputError(fname, at.line, "number " + literal + " is out of range", at.column);
  }
  auto fail = [&](const std::string& key, const std::string& what) -> void {
    throw InputError(fname, line_of_key(text, key), what);
  };
  auto number = [&](const json& obj, const std::string& key, float lo, float hi) -> float {
    const json& v = obj.at(key);
    if (!v.is_number()) fail(key, "'" + key + "' must be a number");
    const float f = v.get<float>();
    if (!(f >= lo && f <= hi))
      fail(key, "'" + key + "' = " + std::to_string(f) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return f;
  };
  auto vec3 = [&](const json& obj, const std::string& key, float lo, float hi) -> glm::vec3 {
    const json& v = obj.at(key);
    if (!v.is_array() || v.size() != 3) fail(key, "'" + key + "' must be an array of 3 numbers");
    glm::vec3 r;
    for (int i = 0; i < 3; ++i) {
      if (!v[static_cast<size_t>(i)].is_number()) fail(key, "'" + key + "' must hold numbers");
      r[i] = v[static_cast<size_t>(i)].get<float>();
      if (!(r[i] >= lo && r[i] <= hi)) fail(key, "'" + key + "' component out of range");
    }
    return r;
  };
  if (!doc.is_object()) throw InputError(fname, 1, "expected a JSON object");
  for (const auto& [key, value] : doc.items())
    if (key != "skin" && key != "parts" && key != "comment") fail(key, "unknown key '" + key + "'");

  if (doc.contains("skin")) {
    const json& s = doc["skin"];
    if (!s.is_object()) fail("skin", "'skin' must be an object");
    SkinParams p;
    struct F { const char* key; float* dst; float lo, hi; bool age = false; };
    const F fields[] = {
        {"melanin", &p.melanin, 0, 1}, {"melanin_brow", &p.melanin_brow, 0, 1},
        {"haemoglobin", &p.haemoglobin, 0, 1}, {"haemoglobin_cheek", &p.haemoglobin_cheek, 0, 1},
        {"haemoglobin_lips", &p.haemoglobin_lips, 0, 1}, {"haemoglobin_nose", &p.haemoglobin_nose, 0, 1},
        {"haemoglobin_ears", &p.haemoglobin_ears, 0, 1}, {"epidermis_mm", &p.epidermis_mm, 0, 2},
        {"sss_scale", &p.sss_scale, 0.01f, 100}, {"ior", &p.ior, 1, 3},
        {"roughness", &p.roughness, 0.01f, 1}, {"roughness_tzone", &p.roughness_tzone, 0.01f, 1},
        {"roughness_lips", &p.roughness_lips, 0.01f, 1}, {"lobe_scale_a", &p.lobe_scale_a, 0.1f, 4},
        {"lobe_scale_b", &p.lobe_scale_b, 0.1f, 4}, {"lobe_mix", &p.lobe_mix, 0, 1},
        {"pore_scale_mm", &p.pore_scale_mm, 0.01f, 10}, {"pore_depth", &p.pore_depth, 0, 2},
        {"wrinkle_darkening", &p.wrinkle_darkening, 0, 1}, {"wrinkle_normal", &p.wrinkle_normal, 0, 10},
        {"brow_density_per_mm2", &p.brow_density_per_mm2, 0, 20}, {"brow_length_mm", &p.brow_length_mm, 0.1f, 50},
        {"brow_radius_mm", &p.brow_radius_mm, 0.001f, 1}, {"lash_density_per_mm2", &p.lash_density_per_mm2, 0, 50},
        {"lash_length_mm", &p.lash_length_mm, 0.1f, 50}, {"lash_radius_mm", &p.lash_radius_mm, 0.001f, 1},
        {"lentigo_amount", &p.lentigo_amount, 0, 1, true}, {"lentigo_melanin", &p.lentigo_melanin, 0, 0.5f},
        {"lentigo_scale_mm", &p.lentigo_scale_mm, 0.5f, 50}, {"texture_depth", &p.texture_depth, 0, 2, true},
        {"hair_grey", &p.hair_grey, 0, 1, true}};
    for (const auto& [key, value] : s.items()) {
      bool known = key == "mfp_mm" || key == "comment";
      for (const F& f : fields) known = known || key == f.key;
      if (!known) fail(key, "unknown skin parameter '" + key + "'");
    }
    for (const F& f : fields)
      if (s.contains(f.key)) *f.dst = number(s, f.key, f.lo, f.hi);
    if (s.contains("mfp_mm")) p.mfp_mm = vec3(s, "mfp_mm", 1e-3f, 100.f);
    // This file is the one home of the skin values: each is given (the age terms default to 0).
    for (const F& f : fields)
      if (!f.age && !s.contains(f.key)) fail("skin", "'skin' has no '" + std::string(f.key) + "'");
    if (!s.contains("mfp_mm")) fail("skin", "'skin' has no 'mfp_mm'");
    *skin = p;
  }

  if (doc.contains("parts")) {
    const json& parts = doc["parts"];
    if (!parts.is_object()) fail("parts", "'parts' must be an object");
    for (const auto& [name, m] : parts.items()) {
      surface::Part part = surface::Part::Skin;
      if (!surface::part_from_name(name, &part)) fail(name, "unknown part '" + name + "'");
      if (!m.is_object()) fail(name, "part '" + name + "' must be an object");
      Material mat;
      for (const auto& [key, value] : m.items()) {
        if (key == "kind") {
          const std::string k = value.is_string() ? value.get<std::string>() : "";
          if (k == "subsurface") mat.kind = Material::Kind::Subsurface;
          else if (k == "diffuse") mat.kind = Material::Kind::Diffuse;
          else if (k == "dielectric") mat.kind = Material::Kind::Dielectric;
          else if (k == "hair") mat.kind = Material::Kind::Hair;
          else fail(name, "part '" + name + "': unknown kind '" + k + "'");
        } else if (key == "pattern") {
          const std::string k = value.is_string() ? value.get<std::string>() : "";
          if (k == "none") mat.pattern = Material::Pattern::None;
          else if (k == "skin") mat.pattern = Material::Pattern::Skin;
          else if (k == "iris") mat.pattern = Material::Pattern::Iris;
          else if (k == "sclera") mat.pattern = Material::Pattern::Sclera;
          else if (k == "teeth") mat.pattern = Material::Pattern::Teeth;
          else if (k == "tongue") mat.pattern = Material::Pattern::Tongue;
          else fail(name, "part '" + name + "': unknown pattern '" + k + "'");
        } else if (key == "albedo_srgb") {
          mat.albedo = srgb_to_acescg(vec3(m, key, 0.f, 1.f));
        } else if (key == "albedo_acescg") {
          mat.albedo = vec3(m, key, 0.f, 1.f);
        } else if (key == "mfp_mm") {
          mat.mfp_mm = vec3(m, key, 1e-3f, 100.f);
        } else if (key == "roughness") {
          mat.roughness = number(m, key, 0.001f, 1.f);
        } else if (key == "specular") {
          mat.specular = number(m, key, 0.f, 1.f);
        } else if (key == "ior") {
          mat.ior = number(m, key, 1.f, 3.f);
        } else if (key != "comment") {
          fail(key, "part '" + name + "': unknown key '" + key + "'");
        }
      }
      (*table)[static_cast<size_t>(part)] = mat;
    }
  }
}

void load_default_materials(Scene* scene) {
  load_materials(data_file("materials/default.json"), &scene->materials, &scene->skin);
}

float melanin_for_tone(float tone, float base) {
  constexpr float kDefaultTone = surface::HeadParams{}.skin_tone, kDarkest = 0.43f;
  if (tone <= kDefaultTone) return base * (0.4f + 0.6f * tone / kDefaultTone);
  return base + (kDarkest - base) * std::pow((tone - kDefaultTone) / (1.f - kDefaultTone), 1.5f);
}

SkinParams default_skin() {
  Scene scene;
  load_default_materials(&scene);
  return scene.skin;
}

// ---------------------------------------------------------------------------------------------
// Shading.
namespace {
float gauss(glm::vec3 p, glm::vec3 c, float sigma) {
  const glm::vec3 d = p - c;
  return std::exp(-glm::dot(d, d) / (2.f * sigma * sigma));
}
glm::vec3 mix(glm::vec3 a, glm::vec3 b, float t) { return a + (b - a) * t; }
}  // namespace

MaterialContext::MaterialContext(const Scene& scene)
    : table_(&scene.materials), skin_(scene.skin), fine_lines_(scene.fine_lines.empty() ? nullptr : &scene.fine_lines),
      fine_displaced_(scene.fine_lines_displaced) {
  albedo_table_.resize(static_cast<size_t>(kTable) * kTable);
  for (int j = 0; j < kTable; ++j)
    for (int i = 0; i < kTable; ++i)
      albedo_table_[static_cast<size_t>(j) * kTable + i] =
          skin_albedo(kMaxMelanin * static_cast<float>(i) / (kTable - 1),
                      kMaxBlood * static_cast<float>(j) / (kTable - 1), skin_.epidermis_mm);
  lm_ = scene.landmarks;
  // Estimate missing landmarks from the rest-space geometry of the tagged parts.
  glm::vec3 lo(1e30f), hi(-1e30f), nose(0.f, 0.f, -1e30f);
  glm::vec3 eye_sum[2]{glm::vec3(0.f), glm::vec3(0.f)}, brow_sum[2]{glm::vec3(0.f), glm::vec3(0.f)};
  int eye_n[2]{0, 0}, brow_n[2]{0, 0};
  bool has_brow_outline = false;  // the first mesh with brows (the skin)
  for (const surface::RefinedMesh& m : scene.meshes) {
    const auto& P = m.Pref.size() == m.P.size() ? m.Pref : m.P;
    for (size_t t = 0; t < m.triangle_count() && t < m.tri_parts.size(); ++t) {
      const surface::Part part = m.tri_parts[t];
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 p = P[m.indices[t * 3 + static_cast<size_t>(k)]];
        const int side = p.x >= 0.f ? 0 : 1;  // 0 = head's left (+X)
        if (part == surface::Part::Skin || part == surface::Part::Lips || part == surface::Part::Brow) {
          lo = glm::min(lo, p);
          hi = glm::max(hi, p);
          if (std::abs(p.x) < 12.f && p.z > nose.z) nose = p;
        }
        if (part == surface::Part::Iris || part == surface::Part::Pupil) { eye_sum[side] += p; ++eye_n[side]; }
        if (part == surface::Part::Brow) { brow_sum[side] += p; ++brow_n[side]; }
      }
    }
    if (brow_n[0] + brow_n[1] > 0 && !has_brow_outline) brow_outline_ = BrowOutline(m), has_brow_outline = true;
  }
  if (lo.x > hi.x) { lo = glm::vec3(-75.f, -115.f, -100.f); hi = glm::vec3(75.f, 115.f, 100.f); nose = {0.f, 0.f, 100.f}; }
  auto fallback = [&](const std::string& name, glm::vec3 v) { lm_.emplace(name, v); };
  auto has = [&](const std::string& name) { return lm_.count(name) > 0; };
  fallback("nose.tip", nose);
  const glm::vec3 n = lm_["nose.tip"];
  const float half_w = 0.5f * (hi.x - lo.x);
  const char* sides[2] = {"l", "r"};
  for (int s = 0; s < 2; ++s) {
    const float sx = s == 0 ? 1.f : -1.f;
    const std::string sd = sides[s];
    const std::string eye = "eye_" + sd;
    // Eye centre: the iris/pupil centroid, else between the eye corners, else a guess.
    if (eye_n[s]) fallback(eye + ".centre", eye_sum[s] / float(eye_n[s]));
    if (has(eye + ".inner") && has(eye + ".outer")) fallback(eye + ".centre", 0.5f * (lm_[eye + ".inner"] + lm_[eye + ".outer"]));
    fallback(eye + ".centre", n + glm::vec3(sx * 32.f, 30.f, -28.f));
    const glm::vec3 e = lm_[eye + ".centre"];
    if (has("brow_" + sd + ".mid")) fallback("brow_" + sd, lm_["brow_" + sd + ".mid"]);
    fallback("brow_" + sd, brow_n[s] ? brow_sum[s] / float(brow_n[s]) : e + glm::vec3(0.f, 14.f, 4.f));
    // Cheek: below the eye, outside the mouth corner.
    if (has("mouth.corner_" + sd)) {
      const glm::vec3 m = lm_["mouth.corner_" + sd];
      fallback("cheek_" + sd, glm::vec3(0.5f * (e.x + m.x) + sx * 10.f, 0.55f * e.y + 0.45f * m.y, 0.5f * (e.z + m.z)));
    }
    fallback("cheek_" + sd, n + glm::vec3(sx * 40.f, -10.f, -30.f));
    fallback("nose.wing_" + sd, n + glm::vec3(sx * 15.f, -12.f, -14.f));
    fallback("ear_" + sd, glm::vec3(sx * (half_w - 6.f), e.y - 12.f, n.z - 100.f));
    eye_[s] = lm_[eye + ".centre"];
    brow_[s] = lm_["brow_" + sd];
    cheek_[s] = lm_["cheek_" + sd];
    ear_[s] = lm_["ear_" + sd];
    wing_[s] = lm_["nose.wing_" + sd];
  }
  nose_ = n;
}

glm::vec3 MaterialContext::tabulated_albedo(float melanin, float blood) const {
  if (melanin < 0.f || blood < 0.f || melanin > kMaxMelanin || blood > kMaxBlood)
    return skin_albedo(melanin, blood, skin_.epidermis_mm);
  const float x = melanin / kMaxMelanin * (kTable - 1), y = blood / kMaxBlood * (kTable - 1);
  const int i = std::min(static_cast<int>(x), kTable - 2), j = std::min(static_cast<int>(y), kTable - 2);
  const float fx = x - static_cast<float>(i), fy = y - static_cast<float>(j);
  auto at = [&](int a, int b) { return albedo_table_[static_cast<size_t>(b) * kTable + a]; };
  return mix(mix(at(i, j), at(i + 1, j), fx), mix(at(i, j + 1), at(i + 1, j + 1), fx), fy);
}

glm::vec3 MaterialContext::landmark(const std::string& name) const {
  const auto it = lm_.find(name);
  return it == lm_.end() ? glm::vec3(0.f) : it->second;
}

void MaterialContext::shade_skin(const SurfaceHit& hit, ShadingPoint* sp) const {
  const SkinParams& s = skin_;
  const glm::vec3 p = hit.pref;
  // Chromophore maps.
  const float blotch = fbm(p * (1.f / 14.f), 4, 11u);
  const float fine = fbm(p * (1.f / 2.2f), 2, 23u);
  // Mottling grows with age (uneven melanin); lentigines are irregular spots on the sun-exposed
  // face (the front, above the jaw), none on the lips.
  const float mottle = 1.f + s.lentigo_amount;
  float melanin = s.melanin * (1.f - 0.25f * mottle + 0.5f * mottle * blotch) * (0.92f + 0.16f * fine);
  if (s.lentigo_amount > 0.f && hit.part != surface::Part::Lips) {
    const float exposed = smoothstep(nose_.z - 75.f, nose_.z - 45.f, p.z) * smoothstep(nose_.y - 80.f, nose_.y - 55.f, p.y);
    const float spots = fbm(p * (1.f / s.lentigo_scale_mm), 2, 131u);
    const float t = 1.f - 0.42f * s.lentigo_amount;
    melanin += s.lentigo_melanin * exposed * smoothstep(t, t + 0.05f, spots) * (0.6f + 0.4f * fine);
  }
  if (hit.part == surface::Part::Brow) melanin += s.melanin_brow * brow_outline_.density(p);
  const float lids = std::max(gauss(p, eye_[0], 11.f), gauss(p, eye_[1], 11.f));
  melanin *= 1.f - 0.35f * lids;  // lighter, thinner lid skin
  float blood = s.haemoglobin * (0.7f + 0.6f * fbm(p * (1.f / 9.f), 3, 37u));
  blood += s.haemoglobin_cheek * std::max(gauss(p, cheek_[0], 24.f), gauss(p, cheek_[1], 24.f));
  blood += s.haemoglobin_nose * std::max(gauss(p, nose_, 13.f), std::max(gauss(p, wing_[0], 7.f), gauss(p, wing_[1], 7.f)));
  blood += s.haemoglobin_ears * std::max(gauss(p, ear_[0], 26.f), gauss(p, ear_[1], 26.f));
  blood += 0.4f * s.haemoglobin_cheek * lids;
  if (hit.part == surface::Part::Lips) blood += s.haemoglobin_lips;
  sp->albedo = tabulated_albedo(melanin, blood);
  // Wrinkle grooves are darker (shadowed, compressed).
  sp->albedo *= 1.f - s.wrinkle_darkening * std::clamp(hit.wrinkle, 0.f, 1.f);
  // Fine permanent lines (render/fine_lines.h): the groove's shadowed floor, then its normal below.
  glm::vec3 fine_grad(0.f);
  const float fine_depth = fine_lines_ ? fine_lines_->depth(p, &fine_grad) : 0.f;
  sp->albedo *= 1.f - s.wrinkle_darkening * std::clamp(fine_depth / 0.25f, 0.f, 1.f);
  sp->mfp_mm = s.mfp_mm * s.sss_scale;

  // Regional roughness: an oilier T-zone, smoother lips.
  const glm::vec3 nose = nose_;
  const float brow_y = 0.5f * (brow_[0].y + brow_[1].y);
  const float forehead = smoothstep(brow_y + 4.f, brow_y + 16.f, p.y) * (1.f - smoothstep(40.f, 60.f, std::abs(p.x)));
  const float tzone = std::max(forehead, gauss(p, nose, 16.f));
  float rough = s.roughness + (s.roughness_tzone - s.roughness) * tzone;
  if (hit.part == surface::Part::Lips) rough = s.roughness_lips;
  sp->coat.alpha = rough;
  sp->coat.ior = s.ior;
  sp->coat.scale_a = s.lobe_scale_a;
  sp->coat.scale_b = s.lobe_scale_b;
  sp->coat.mix = s.lobe_mix;
  sp->ior = s.ior;

  // Pores: pits at Worley feature points in rest space, stronger on nose and cheeks, none on lips.
  if (hit.part != surface::Part::Lips && s.pore_depth > 0.f) {
    glm::vec3 grad_f;
    const float cell = s.pore_scale_mm;
    const float f = worley(p * (1.f / cell), 101u, &grad_f);
    constexpr float kPit = 0.32f;  // pit radius in cells
    // Height profile h = -(1 - smoothstep(0, kPit, f)): slope dh/df = 6 t (1 - t) / kPit.
    const float t = std::clamp(f / kPit, 0.f, 1.f);
    const float slope = 6.f * t * (1.f - t) / kPit;
    const float region = 0.5f + 0.8f * std::max(gauss(p, nose, 18.f),
                                                std::max(gauss(p, cheek_[0], 26.f), gauss(p, cheek_[1], 26.f)));
    const glm::vec3 grad_rest = (s.pore_depth * 0.12f * region * slope) * grad_f;  // d(height)/d(pref), mm/mm
    const glm::vec3 g = surface_gradient(hit.e1, hit.e2, glm::dot(grad_rest, hit.e1_rest), glm::dot(grad_rest, hit.e2_rest));
    sp->n = glm::normalize(sp->n - g);
  }
  // Microrelief: the polygonal furrows between Worley cells deepen with age.
  if (s.texture_depth > 0.f && hit.part != surface::Part::Lips) {
    glm::vec3 grad_f;
    worley(p * (1.f / 1.1f), 211u, &grad_f);
    const glm::vec3 grad_rest = (0.09f * s.texture_depth) * grad_f;
    const glm::vec3 g = surface_gradient(hit.e1, hit.e2, glm::dot(grad_rest, hit.e1_rest), glm::dot(grad_rest, hit.e2_rest));
    sp->n = glm::normalize(sp->n + g);
  }
  // Fine lines not already displaced into the geometry tilt the normal across the groove.
  if (fine_depth > 0.f && !fine_displaced_) {
    const glm::vec3 g = surface_gradient(hit.e1, hit.e2, glm::dot(fine_grad, hit.e1_rest), glm::dot(fine_grad, hit.e2_rest));
    sp->n = glm::normalize(sp->n + s.wrinkle_normal * g);
  }
  if (hit.wrinkle > 0.f || glm::dot(hit.wrinkle_gradient, hit.wrinkle_gradient) > 0.f) {
    const glm::vec3 g = hit.wrinkle_gradient - glm::dot(hit.wrinkle_gradient, sp->n) * sp->n;
    sp->n = glm::normalize(sp->n + s.wrinkle_normal * g);
  }
}

ShadingPoint MaterialContext::shade(const SurfaceHit& hit) const {
  // Skin under the brows and lashes is skin; the hairs themselves use the Brow / Lash entries.
  const surface::Part part =
      ((hit.part == surface::Part::Brow || hit.part == surface::Part::Lash) && !hit.hair) ? surface::Part::Skin : hit.part;
  const Material& m = (*table_)[static_cast<size_t>(part)];
  ShadingPoint sp;
  sp.kind = m.kind;
  sp.albedo = m.albedo;
  sp.mfp_mm = m.mfp_mm;
  sp.n = hit.ns;
  sp.coat.alpha = m.roughness;
  sp.coat.ior = m.ior;
  sp.coat.weight = m.specular;
  sp.ior = m.ior;
  const glm::vec3 p = hit.pref;
  switch (m.pattern) {
    case Material::Pattern::Skin: {
      const float w = sp.coat.weight;
      shade_skin(hit, &sp);
      sp.coat.weight = w;
      break;
    }
    case Material::Pattern::Iris: {
      const glm::vec3 c = eye_[p.x >= 0.f ? 0 : 1];
      const glm::vec3 d = p - c;
      const float r = std::sqrt(d.x * d.x + d.y * d.y);
      const float a = std::atan2(d.y, d.x);
      const float fibres = value_noise(glm::vec3(a * 24.f, r * 1.5f, 3.f), 57u);
      const float crypts = fbm(glm::vec3(a * 8.f, r * 3.f, 1.f), 3, 71u);
      glm::vec3 col = m.albedo * (0.55f + 0.9f * fibres) * (0.8f + 0.4f * crypts);
      col = mix(col, m.albedo * 1.5f, 0.5f * (1.f - smoothstep(1.5f, 3.2f, r)));  // collarette
      col *= 1.f - 0.7f * smoothstep(4.6f, 6.0f, r);                              // limbal ring
      sp.albedo = glm::clamp(col, glm::vec3(0.f), glm::vec3(0.95f));
      break;
    }
    case Material::Pattern::Sclera: {
      const float veins = 1.f - smoothstep(0.f, 0.035f, std::abs(fbm(p * 0.35f, 4, 91u) - 0.5f));
      const glm::vec3 c = eye_[p.x >= 0.f ? 0 : 1];
      const float away = smoothstep(6.f, 12.f, glm::length(glm::vec2(p.x - c.x, p.y - c.y)));
      sp.albedo = mix(m.albedo, m.albedo * glm::vec3(1.f, 0.45f, 0.4f), 0.6f * veins * away);
      sp.albedo = mix(sp.albedo, sp.albedo * glm::vec3(1.f, 0.88f, 0.85f), 0.4f * away);
      break;
    }
    case Material::Pattern::Teeth: {
      const float v = fbm(p * 0.5f, 3, 13u);
      sp.albedo = m.albedo * glm::vec3(1.f, 0.97f - 0.06f * v, 0.9f - 0.12f * v);
      break;
    }
    case Material::Pattern::Tongue: {
      glm::vec3 grad;
      const float f = worley(p * (1.f / 0.8f), 7u, &grad);
      const glm::vec3 g = surface_gradient(hit.e1, hit.e2, glm::dot(grad, hit.e1_rest), glm::dot(grad, hit.e2_rest));
      sp.n = glm::normalize(sp.n + 0.15f * (1.f - std::min(f, 1.f)) * g);
      sp.albedo = m.albedo * (0.85f + 0.3f * fbm(p * 0.3f, 3, 17u));
      break;
    }
    case Material::Pattern::None:
      // Grey hairs: a share hair_grey of the strands (picked by the strand's number) lose their pigment.
      if (hit.hair && skin_.hair_grey > 0.f) {
        const float r = std::fmod(hit.uv.x * 7919.f, 1.f);
        if (r < skin_.hair_grey) sp.albedo = glm::vec3(0.50f, 0.49f, 0.47f);
      }
      break;
  }
  // Keep the perturbed normal on the same side as the geometric one.
  if (glm::dot(sp.n, hit.ng) * glm::dot(hit.ns, hit.ng) < 0.f) sp.n = hit.ns;
  return sp;
}

}  // namespace mien::render
