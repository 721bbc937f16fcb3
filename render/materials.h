#pragma once
// Materials: the per-part material table and skin optics loaded from a JSON file
// (scenes/materials/default.json), and the shading of a surface hit: albedo from the procedural
// melanin/haemoglobin maps (driven by rest-space positions and landmarks), regional roughness,
// pore-scale normal detail in rest space, wrinkle-groove darkening and normal tilt, iris and
// sclera patterns. In: Scene + SurfaceHit. Out: ShadingPoint (what the integrator scatters with).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "render/bsdf.h"
#include "render/embree_scene.h"
#include "render/hair.h"
#include "render/scene.h"

namespace mien::render {

// Linear Rec.709/sRGB primaries -> ACEScg (AP1), Bradford D65 -> D60.
glm::vec3 srgb_to_acescg(glm::vec3 rgb);

// Diffuse albedo (ACEScg) of two-layer skin: epidermis with melanin volume fraction `melanin`
// over dermis with blood volume fraction `haemoglobin` (Jacques' chromophore spectra, evaluated
// per wavelength band and averaged into R, G, B).
glm::vec3 skin_albedo(float melanin, float haemoglobin, float epidermis_mm);

// Reads the material table (parts named as surface::part_name spells them: "skin", "mouth_cavity")
// and the skin parameters (a "skin" block gives every SkinParams value but the age terms). Throws
// InputError(file, line, what) on a malformed file, an unknown or missing key, part or kind, or an
// impossible value.
void load_materials(const std::filesystem::path& file, MaterialTable* table, SkinParams* skin);
// load_materials(data_file("materials/default.json"), ...) into the scene.
void load_default_materials(Scene* scene);
// The shipped skin parameters (data_file("materials/default.json") "skin").
SkinParams default_skin();

// Skin tone (0 very light .. 1 very dark, a scene's `skin_tone`) as the epidermal melanin volume
// fraction: the default tone 0.3 keeps the material file's melanin (`base`), tone 0 gives 40 % of
// it, tone 1 gives 43 % (very dark skin, the top of Jacques' 1.3-43 % range).
float melanin_for_tone(float tone, float base);

struct ShadingPoint {
  Material::Kind kind = Material::Kind::Diffuse;
  glm::vec3 albedo{0.8f};
  glm::vec3 mfp_mm{1.f};
  glm::vec3 n{0.f, 0.f, 1.f};   // perturbed shading normal (world, same side as the hit's ns)
  SpecularCoat coat;
  float ior = 1.4f;
};

class MaterialContext {
 public:
  explicit MaterialContext(const Scene& scene);
  ShadingPoint shade(const SurfaceHit& hit) const;
  // skin_albedo() for this scene's epidermis, from a bilinear table (exact outside its range).
  glm::vec3 tabulated_albedo(float melanin, float blood) const;
  // Depth (mm) of the scene's fine permanent lines at a rest-space point (0 when it has none).
  float fine_line_depth(const glm::vec3& pref) const { return fine_lines_ ? fine_lines_->depth(pref) : 0.f; }
  // Resolved landmark (scene's, or estimated from the meshes when the scene lacks it).
  glm::vec3 landmark(const std::string& name) const;

 private:
  void shade_skin(const SurfaceHit& hit, ShadingPoint* sp) const;
  const MaterialTable* table_;
  SkinParams skin_;
  const FineLines* fine_lines_ = nullptr;  // the scene's, when it has any
  bool fine_displaced_ = false;            // they are in the geometry: no normal tilt for them
  std::map<std::string, glm::vec3> lm_;
  // skin_albedo() tabulated over (melanin, haemoglobin) for this frame's epidermis, bilinear.
  static constexpr int kTable = 96;
  static constexpr float kMaxMelanin = 0.6f, kMaxBlood = 0.3f;
  std::vector<glm::vec3> albedo_table_;
  // The landmarks the maps use, resolved once (index 0 = the head's left, +X).
  glm::vec3 nose_{0.f}, eye_[2], brow_[2], cheek_[2], ear_[2], wing_[2];
  BrowOutline brow_outline_;  // the brows' melanin thins out to their outline as their hairs do
};

}  // namespace mien::render
