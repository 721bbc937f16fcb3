#pragma once
// Scene: everything the renderer needs for one frame, as plain data — the refined meshes (from
// surface/), a camera, area lights, a studio environment, the material table and skin optics
// (loaded from scenes/materials/*.json), and rest-space landmarks that drive the procedural skin
// maps. RenderSettings says how to render it. No behaviour lives here except small constructors;
// render/renderer.h turns a Scene into a render::Image.
//
// Conventions: millimetres; +Y up, the head looks down +Z. Colours and radiances are linear
// ACEScg (AP1 primaries). Matrices are glm column-vector (p' = M * p).
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "render/fine_lines.h"
#include "surface/refined_mesh.h"

namespace mien::render {

struct Camera {
  glm::vec3 position{0.f, 0.f, 600.f}, target{0.f}, up{0.f, 1.f, 0.f};
  float focal_mm = 85.f;
  float sensor_width_mm = 36.f;   // horizontal film back; vertical follows the image aspect
  float fstop = 0.f;              // 0 = pinhole; else thin lens with aperture focal/fstop
  float focus_distance_mm = 0.f;  // 0 = distance to target
};

// A one-sided area light facing `target`. Emitted radiance is colour * intensity (ACEScg, in
// the same units the environment and image use: a white light of intensity 1 seen directly has
// pixel value 1). Power = radiance * area * pi.
struct Light {
  enum class Shape { Rect, Disk };
  Shape shape = Shape::Rect;
  glm::vec3 position{0.f}, target{0.f};
  glm::vec2 size_mm{300.f, 300.f};   // Rect: width x height; Disk: diameter (x)
  glm::vec3 colour{1.f};
  float intensity = 1.f;
  glm::vec3 up{0.f, 1.f, 0.f};        // orients a Rect's height axis
};

// Procedural studio dome (a vertical gradient from ground through horizon to zenith) or, when
// `latlong_exr` is set, a lat-long (equirectangular) EXR map multiplied by `intensity`.
struct Environment {
  glm::vec3 zenith{0.22f, 0.23f, 0.25f};
  glm::vec3 horizon{0.15f, 0.15f, 0.15f};
  glm::vec3 ground{0.05f, 0.05f, 0.05f};
  float intensity = 1.f;
  float rotation_deg = 0.f;            // about +Y, for the lat-long map
  std::filesystem::path latlong_exr;   // empty = procedural dome
  // A uniform environment of one colour (used by the white furnace test).
  static Environment uniform(glm::vec3 c) { return Environment{c, c, c, 1.f, 0.f, {}}; }
};

// How a part of the face is shaded. Loaded from scenes/materials/default.json.
struct Material {
  enum class Kind { Subsurface, Diffuse, Dielectric, Hair };
  enum class Pattern { None, Skin, Iris, Sclera, Teeth, Tongue };
  Kind kind = Kind::Diffuse;
  Pattern pattern = Pattern::None;
  glm::vec3 albedo{0.8f};       // ACEScg; multiple-scattering albedo for Subsurface
  glm::vec3 mfp_mm{1.f};        // Subsurface: mean free path per channel, mm
  float roughness = 0.4f;       // GGX alpha of the specular lobe(s)
  float specular = 1.f;         // weight of the specular coat (0 = none)
  float ior = 1.4f;             // coat / dielectric index of refraction
};

// Skin optics and the procedural chromophore maps. The values live in one place,
// scenes/materials/default.json "skin" (load_materials() requires each key there, except the age
// terms at the end); they are 0 here until loaded (load_default_materials(), default_skin()).
struct SkinParams {
  float melanin = 0.f;                    // epidermal melanin volume fraction, base
  float melanin_brow = 0.f;               // added in brow regions
  float haemoglobin = 0.f;                // dermal blood volume fraction, base
  float haemoglobin_cheek = 0.f;          // added on the cheeks
  float haemoglobin_lips = 0.f;           // added on the lips
  float haemoglobin_nose = 0.f;           // added at the nose tip and alae
  float haemoglobin_ears = 0.f;           // added on the ears
  float epidermis_mm = 0.f;               // epidermis thickness
  glm::vec3 mfp_mm{0.f};                  // mean free paths (R, G, B), mm
  float sss_scale = 0.f;                  // scales mfp (artistic)
  float ior = 0.f;
  float roughness = 0.f;                  // GGX alpha, base
  float roughness_tzone = 0.f;            // forehead and nose (oilier)
  float roughness_lips = 0.f;
  float lobe_scale_a = 0.f, lobe_scale_b = 0.f, lobe_mix = 0.f;  // dual lobe specular
  float pore_scale_mm = 0.f;              // pore cell size
  float pore_depth = 0.f;                 // normal perturbation strength of pores
  float wrinkle_darkening = 0.f;          // albedo *= 1 - k * clamp(depth/1mm)
  float wrinkle_normal = 0.f;             // normal tilt per mm/mm of wrinkle-depth gradient
  // Hairs grown on Brow- and Lash-tagged skin (render/hair.h).
  float brow_density_per_mm2 = 0.f, brow_length_mm = 0.f, brow_radius_mm = 0.f;
  float lash_density_per_mm2 = 0.f, lash_length_mm = 0.f, lash_radius_mm = 0.f;
  float lentigo_melanin = 0.f;            // melanin fraction added at a lentigo's centre
  float lentigo_scale_mm = 0.f;           // lentigo cell size
  // Age (render/skin_ageing.h sets these from scenes/tables/skin_ageing.txt; 0 = a young adult,
  // so the shipped materials leave them out).
  float lentigo_amount = 0.f;             // 0..1: share of sun-exposed skin with lentigines
  float texture_depth = 0.f;              // normal strength of the cross-hatched microrelief
  float hair_grey = 0.f;                  // 0..1: share of brow and lash hairs that are grey
};

using MaterialTable = std::array<Material, static_cast<size_t>(surface::Part::Count)>;

struct Scene {
  std::vector<surface::RefinedMesh> meshes;
  Camera camera;
  std::vector<Light> lights;
  Environment environment;
  MaterialTable materials{};              // by surface::Part; see load_materials()
  SkinParams skin;
  // Rest-space (Pref) landmarks, mm, "_l" = the head's left (+X). The skin maps use "nose.tip",
  // "nose.wing_l/r", "eye_l/r.centre" (else the iris centroid, else between "eye_l.inner" and
  // "eye_l.outer"), "brow_l/r" (else "brow_l.mid"), "cheek_l/r" (else from the eye and
  // "mouth.corner_l"), "ear_l/r"; whatever is missing is estimated (render/materials.h).
  std::map<std::string, glm::vec3> landmarks;
  bool brows_as_curves = true;            // grow Embree curve hairs on Brow/Lash-tagged skin
  FineLines fine_lines;                   // fine permanent age lines in rest space (may be empty)
  bool fine_lines_displaced = false;      // the skin mesh carries them (render/displacement.h)
};

struct RenderSettings {
  int width = 128, height = 128, spp = 16, max_bounces = 8, sss_max_steps = 256;
  // Adaptive sampling (render/renderer.h): when > 0, each pixel stops once its estimated standard
  // error, weighted like the display (the relative error at middle grey), is below this, after at
  // least `min_spp` and at most `spp` samples; 0 = every pixel takes exactly `spp`.
  float noise_threshold = 0.f;
  int min_spp = 16;
  // Adds a "variance" layer: each pixel's unbiased sample variance of one sample's beauty, per
  // channel (for error measures such as render/bench.h; not written by `mien render`).
  bool variance_layer = false;
  // Random walks per camera-visible subsurface hit (walk splitting, render/integrator.h); 3 lets
  // each colour channel lead one walk, which removes most of the chroma noise of skin.
  int sss_walks = 3;
  // Least probability with which a camera ray takes the reflection at a smooth dielectric (the
  // cornea); 0 = by Fresnel alone. Unbiased either way (render/integrator.h).
  float camera_reflection_min = 1.f / 3.f;
  std::uint64_t seed = 0;
  int frame = 0;
  int threads = 0;              // 0 = all
  bool final_quality = false;   // BVH build quality HIGH vs MEDIUM
  float filter_width_px = 3.f;  // Blackman-Harris total width
  // How area lights are reached: both strategies combined by MIS (the default), or only one of
  // them (for tests: each alone is unbiased, so all three agree on average).
  enum class LightSampling { Mis, LightsOnly, BsdfOnly };
  LightSampling light_sampling = LightSampling::Mis;
};

}  // namespace mien::render
