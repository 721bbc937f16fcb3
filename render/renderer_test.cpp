#include "render/renderer.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <filesystem>

#include <ImfRgbaFile.h>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "core/error.h"
#include "render/camera.h"
#include "render/lights.h"
#include "render/materials.h"
#include "render/test_frame_hash.h"
#include "render/test_shapes.h"

namespace mien::render {
namespace {

Material diffuse(glm::vec3 albedo) {
  Material m;
  m.kind = Material::Kind::Diffuse;
  m.albedo = albedo;
  m.specular = 0.f;
  return m;
}

// An absorbing, coloured subsurface material, red scattering furthest as in skin.
Material coloured_subsurface() {
  Material m;
  m.kind = Material::Kind::Subsurface;
  m.albedo = {0.8f, 0.45f, 0.3f};
  m.mfp_mm = {3.f, 1.5f, 0.8f};
  return m;
}

Scene sphere_scene(const Material& skin) {
  Scene s;
  s.materials.fill(diffuse(glm::vec3(0.5f)));
  s.materials[static_cast<size_t>(surface::Part::Skin)] = skin;
  s.meshes.push_back(testing::uv_sphere({0.f, 0.f, 0.f}, 50.f));
  s.camera.position = {0.f, 0.f, 400.f};
  s.camera.target = {0.f, 0.f, 0.f};
  s.camera.focal_mm = 85.f;
  return s;
}

// A rect light at `position` aimed at the origin.
Light key_light(glm::vec3 position, glm::vec2 size_mm, float intensity) {
  Light key;
  key.shape = Light::Shape::Rect;
  key.position = position;
  key.target = {0.f, 0.f, 0.f};
  key.size_mm = size_mm;
  key.intensity = intensity;
  return key;
}

// Mean of a 3-channel quantity over pixels whose alpha is 1 (fully covered).
glm::dvec3 covered_mean(const Image& img, const std::string& layer) {
  const ImageLayer* beauty = img.find("beauty");
  const ImageLayer* l = img.find(layer);
  const size_t nc = l->channels.size();
  glm::dvec3 sum(0.0);
  int n = 0;
  for (size_t i = 0; i < static_cast<size_t>(img.width) * img.height; ++i) {
    if (beauty->pixels[i * 4 + 3] < 1.f) continue;
    for (size_t c = 0; c < 3; ++c) sum[static_cast<int>(c)] += l->pixels[i * nc + c];
    ++n;
  }
  return n ? sum / static_cast<double>(n) : sum;
}

TEST(Renderer, WhiteFurnaceDiffuse) {
  // An albedo-1 diffuse sphere under a uniform environment is invisible: it returns the
  // environment (here 0.7) everywhere.
  Scene s = sphere_scene(diffuse(glm::vec3(1.f)));
  s.environment = Environment::uniform(glm::vec3(0.7f));
  RenderSettings rs;
  rs.width = rs.height = 48;
  rs.spp = 16;
  const Image img = render_frame(s, rs);
  const glm::dvec3 m = covered_mean(img, "beauty");
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c], 0.7, 0.025 * 0.7) << c;
}

TEST(Renderer, WhiteFurnaceSubsurface) {
  // A non-absorbing subsurface sphere without a coat also returns the environment: the random
  // walk loses no energy and its exit vertex is an albedo-1 Lambertian.
  Material m;
  m.kind = Material::Kind::Subsurface;
  m.albedo = glm::vec3(1.f);
  m.mfp_mm = {20.f, 15.f, 10.f};
  m.specular = 0.f;
  Scene s = sphere_scene(m);
  s.environment = Environment::uniform(glm::vec3(1.f));
  RenderSettings rs;
  rs.width = rs.height = 32;
  rs.spp = 16;
  rs.max_bounces = 16;
  rs.sss_max_steps = 4096;
  for (int walks : {1, 3}) {  // with and without walk splitting
    rs.sss_walks = walks;
    const Image img = render_frame(s, rs);
    const glm::dvec3 mean = covered_mean(img, "beauty");
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], 1.0, 0.025) << c << " walks " << walks;
    // ... and all of it is subsurface light.
    const glm::dvec3 sss = covered_mean(img, "sss");
    EXPECT_NEAR(sss.x, mean.x, 1e-3);
  }
}

TEST(Renderer, WalkSplittingKeepsTheMeanAndLowersTheNoise) {
  // An absorbing, coloured subsurface sphere under a rect light: three walks per camera hit
  // (one led by each channel) give the same image on average as one walk at three times the
  // samples, and less noise than one walk at the same samples.
  Material m = coloured_subsurface();
  m.specular = 0.f;
  Scene s = sphere_scene(m);
  s.environment = Environment::uniform(glm::vec3(0.2f));
  s.lights.push_back(key_light({150.f, 150.f, 250.f}, {120.f, 120.f}, 4.f));
  RenderSettings rs;
  rs.width = rs.height = 32;
  rs.spp = 48;
  rs.sss_walks = 1;
  const Image ref = render_frame(s, rs);
  rs.spp = 16;
  const Image one = render_frame(s, rs);
  rs.sss_walks = 3;
  const Image split = render_frame(s, rs);
  const glm::dvec3 mr = covered_mean(ref, "beauty"), ms = covered_mean(split, "beauty");
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(ms[c], mr[c], 0.03 * mr[c]) << c;
  auto error = [&](const Image& img) {
    const ImageLayer *a = ref.find("beauty"), *b = img.find("beauty");
    double e = 0;
    for (size_t i = 0; i < a->pixels.size(); i += 4)
      if (a->pixels[i + 3] >= 1.f)
        for (size_t c = 0; c < 3; ++c) e += std::pow(a->pixels[i + c] - b->pixels[i + c], 2.0);
    return e;
  };
  EXPECT_LT(error(split), 0.75 * error(one));
}

TEST(Renderer, EveryCameraSampleOnSkinGetsItsSubsurfaceLight) {
  // The walks light their exits whichever lobe the path goes on by: at one sample per pixel no
  // lit pixel of a coated subsurface sphere lacks subsurface light. (Choosing the whole lobe
  // left it out of p_spec of the samples, 5 % head-on and up to half at grazing angles: 13 % of
  // this sphere's pixels.)
  Material m = coloured_subsurface();
  m.roughness = 0.3f;
  Scene s = sphere_scene(m);
  s.environment = Environment::uniform(glm::vec3(0.f));
  s.lights.push_back(key_light({0.f, 0.f, 400.f}, {300.f, 300.f}, 4.f));  // beside the camera
  RenderSettings rs;
  rs.width = rs.height = 48;
  rs.spp = 1;
  rs.sss_walks = 3;  // (one walk alone fails to exit lit skin in a few per cent of samples)
  const Image img = render_frame(s, rs);
  const ImageLayer *beauty = img.find("beauty"), *sss = img.find("sss");
  int covered = 0, dark = 0;
  for (size_t i = 0; i < static_cast<size_t>(img.width) * img.height; ++i) {
    if (beauty->pixels[i * 4 + 3] < 1.f) continue;
    ++covered;
    if (!(sss->pixels[i * 3] > 0.f)) ++dark;
  }
  ASSERT_GT(covered, 500);
  EXPECT_LT(dark, covered / 100) << dark << " of " << covered << " covered pixels without subsurface light";
}

TEST(Renderer, SubsurfaceDoesNotDependOnTriangleWinding) {
  Material m;
  m.kind = Material::Kind::Subsurface;
  m.albedo = glm::vec3(0.6f);
  m.mfp_mm = glm::vec3(2.f);
  Scene s = sphere_scene(m);
  s.environment = Environment::uniform(glm::vec3(1.f));
  RenderSettings rs;
  rs.width = rs.height = 24;
  rs.spp = 4;
  const Image a = render_frame(s, rs);
  for (size_t t = 0; t < s.meshes[0].triangle_count(); ++t)
    std::swap(s.meshes[0].indices[t * 3 + 1], s.meshes[0].indices[t * 3 + 2]);
  const Image b = render_frame(s, rs);
  const glm::dvec3 sa = covered_mean(a, "sss"), sb = covered_mean(b, "sss");
  EXPECT_GT(sa.x, 0.3);
  EXPECT_NEAR(sb.x, sa.x, 0.03 * sa.x);
}

TEST(Renderer, SubsurfaceWalksStayInTheirTissue) {
  // A dark mouth cavity 1 mm under a translucent skin sphere: skin walks are bounded by skin
  // only, so the sphere looks the same with or without it (it would darken, most in red, if
  // walks could end on it).
  Material m;
  m.kind = Material::Kind::Subsurface;
  m.albedo = {0.8f, 0.5f, 0.4f};
  m.mfp_mm = {3.f, 1.5f, 1.f};
  m.specular = 0.f;
  Scene s = sphere_scene(m);
  s.materials[static_cast<size_t>(surface::Part::MouthCavity)] = diffuse(glm::vec3(0.02f));
  s.environment = Environment::uniform(glm::vec3(1.f));
  RenderSettings rs;
  rs.width = rs.height = 24;
  rs.spp = 16;
  const glm::dvec3 alone = covered_mean(render_frame(s, rs), "beauty");
  s.meshes.push_back(testing::uv_sphere({0.f, 0.f, 0.f}, 49.f, surface::Part::MouthCavity));
  const glm::dvec3 with_cavity = covered_mean(render_frame(s, rs), "beauty");
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(with_cavity[c], alone[c], 0.02 * alone[c]) << c;
  EXPECT_GT(alone.x, 0.5);
}

TEST(Renderer, DielectricReflectionChoiceKeepsTheMean) {
  // A clear dielectric sphere (the cornea's material) under a two-tone dome and a light: camera
  // rays that take the reflection a third of the time (weighted f/q, (1-f)/(1-q)) give the same
  // image on average as choosing by Fresnel alone. Under a uniform sky it returns the sky.
  Material glass;
  glass.kind = Material::Kind::Dielectric;
  glass.ior = 1.376f;
  Scene s = sphere_scene(diffuse(glm::vec3(0.5f)));
  s.meshes[0] = testing::uv_sphere({0.f, 0.f, 0.f}, 50.f, surface::Part::Cornea);
  s.materials[static_cast<size_t>(surface::Part::Cornea)] = glass;
  s.environment = Environment{glm::vec3(0.1f, 0.2f, 1.f), glm::vec3(0.5f), glm::vec3(1.f, 0.2f, 0.05f), 1.f, 0.f, {}};
  RenderSettings rs;
  rs.width = rs.height = 32;
  rs.spp = 64;
  rs.max_bounces = 32;
  rs.camera_reflection_min = 0.f;
  const glm::dvec3 fresnel = covered_mean(render_frame(s, rs), "beauty");
  rs.camera_reflection_min = 1.f / 3.f;
  const glm::dvec3 boosted = covered_mean(render_frame(s, rs), "beauty");
  rs.camera_reflection_min = 0.9f;
  const glm::dvec3 mostly = covered_mean(render_frame(s, rs), "beauty");
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(boosted[c], fresnel[c], 0.02 * fresnel[c]) << c;
    EXPECT_NEAR(mostly[c], fresnel[c], 0.03 * fresnel[c]) << c;
  }
  s.environment = Environment::uniform(glm::vec3(0.8f));
  rs.spp = 16;
  rs.camera_reflection_min = 1.f / 3.f;
  const glm::dvec3 m = covered_mean(render_frame(s, rs), "beauty");
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c], 0.8, 0.02 * 0.8) << c;
}

TEST(Renderer, RaysAfterADiffuseVertexPassThroughTheCornea) {
  // A clear ball of the cornea's material beside a lit diffuse sphere: only the camera's own
  // specular chain sees it. The sphere's pixels (first hit the sphere in both frames) are the
  // same with and without the ball — no caustic, which a glass ball would focus onto the sphere
  // with light no light sample can find — while the ball itself is seen and refracts.
  Material glass;
  glass.kind = Material::Kind::Dielectric;
  glass.ior = 1.376f;
  Scene s = sphere_scene(diffuse(glm::vec3(0.5f)));
  s.environment = Environment::uniform(glm::vec3(0.05f));
  s.lights.push_back(key_light({250.f, 0.f, 60.f}, {60.f, 60.f}, 8.f));
  RenderSettings rs;
  rs.width = rs.height = 48;
  rs.spp = 32;
  const Image without = render_frame(s, rs);
  s.meshes.push_back(testing::uv_sphere({75.f, 0.f, 25.f}, 18.f, surface::Part::Cornea));
  s.materials[static_cast<size_t>(surface::Part::Cornea)] = glass;
  const Image with = render_frame(s, rs);
  const ImageLayer *za = without.find("Z"), *zb = with.find("Z");
  const ImageLayer *a = without.find("beauty"), *b = with.find("beauty");
  double sa = 0, sb = 0;
  int same = 0, ball = 0;
  for (size_t i = 0; i < za->pixels.size(); ++i) {
    if (b->pixels[i * 4 + 3] < 1.f) continue;
    if (a->pixels[i * 4 + 3] < 1.f || std::abs(za->pixels[i] - zb->pixels[i]) > 1e-3f) {
      ++ball;
      continue;
    }
    ++same;
    for (size_t c = 0; c < 3; ++c) {
      sa += a->pixels[i * 4 + c];
      sb += b->pixels[i * 4 + c];
    }
  }
  ASSERT_GT(same, 200);
  EXPECT_GT(ball, 20);  // the ball is in view
  // (The same paths, so equal but for the hits' last bits in another BVH; a ball that caustics
  // adds 2 % here.)
  EXPECT_NEAR(sb, sa, 1e-3 * sa);
}

TEST(Renderer, WhiteFurnaceUnderALatLongMap) {
  // The same furnace through a (uniform) lat-long EXR: environment NEE and BSDF sampling are
  // combined by MIS and must still sum to the environment.
  const int w = 16, h = 8;
  std::vector<Imf::Rgba> px(static_cast<size_t>(w) * h, Imf::Rgba(0.6f, 0.6f, 0.6f, 1.f));
  const auto path = std::filesystem::path(MIEN_BINARY_DIR) / "renderer_test_furnace.exr";
  {
    Imf::RgbaOutputFile out(path.c_str(), w, h, Imf::WRITE_RGBA);
    out.setFrameBuffer(px.data(), 1, w);
    out.writePixels(h);
  }
  Scene s = sphere_scene(diffuse(glm::vec3(1.f)));
  s.environment.latlong_exr = path;
  RenderSettings rs;
  rs.width = rs.height = 32;
  rs.spp = 16;
  const glm::dvec3 m = covered_mean(render_frame(s, rs), "beauty");
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c], 0.6, 0.025 * 0.6) << c;
}

TEST(Renderer, GreyDiffuseUnderUniformSkyReturnsItsAlbedo) {
  Scene s = sphere_scene(diffuse(glm::vec3(0.25f, 0.5f, 0.75f)));
  s.environment = Environment::uniform(glm::vec3(1.f));
  RenderSettings rs;
  rs.width = rs.height = 32;
  rs.spp = 16;
  const glm::dvec3 m = covered_mean(render_frame(s, rs), "beauty");
  EXPECT_NEAR(m.x, 0.25, 0.01);
  EXPECT_NEAR(m.y, 0.5, 0.015);
  EXPECT_NEAR(m.z, 0.75, 0.02);
}

// A diffuse plane (z = 0, facing +Z) under a disk light straight above it, seen from above.
Scene lit_plane(float light_radius) {
  Scene s;
  s.materials.fill(diffuse(glm::vec3(0.5f)));
  s.meshes.push_back(testing::plane({0.f, 0.f, 0.f}, {0.f, 0.f, 1.f}, 400.f));
  s.environment = Environment::uniform(glm::vec3(0.f));
  Light l;
  l.shape = Light::Shape::Disk;
  l.position = {0.f, 0.f, 100.f};
  l.target = {0.f, 0.f, 0.f};
  l.size_mm = {2.f * light_radius, 2.f * light_radius};
  l.intensity = 2.f;
  s.lights.push_back(l);
  s.camera.position = {0.f, 0.f, 1000.f};
  s.camera.target = {0.f, 0.f, 0.f};
  s.camera.focal_mm = 4000.f;  // a narrow view (9 mm wide) of the centre
  return s;
}

TEST(Renderer, LightSamplingStrategiesAgree) {
  // NEE alone, BSDF sampling alone and their MIS combination are each unbiased: same mean.
  // The centre also has an analytic answer: L_out = albedo * L * R^2 / (R^2 + d^2).
  const float radius = 60.f;
  Scene s = lit_plane(radius);
  RenderSettings rs;
  rs.width = rs.height = 24;
  rs.spp = 64;
  rs.max_bounces = 1;
  const double analytic = 0.5 * 2.0 * radius * radius / (radius * radius + 100.0 * 100.0);
  double means[3];
  int k = 0;
  for (auto mode : {RenderSettings::LightSampling::Mis, RenderSettings::LightSampling::LightsOnly,
                    RenderSettings::LightSampling::BsdfOnly}) {
    rs.light_sampling = mode;
    means[k] = covered_mean(render_frame(s, rs), "beauty").x;
    EXPECT_NEAR(means[k], analytic, 0.03 * analytic) << "strategy " << k;
    ++k;
  }
  EXPECT_NEAR(means[0], means[1], 0.02 * analytic);
  EXPECT_NEAR(means[0], means[2], 0.03 * analytic);
}

TEST(Renderer, RectLightStrategiesAgree) {
  Scene s = lit_plane(60.f);
  s.lights[0].shape = Light::Shape::Rect;
  s.lights[0].size_mm = {150.f, 80.f};
  s.lights[0].position = {30.f, -20.f, 120.f};
  s.camera.focal_mm = 85.f;
  RenderSettings rs;
  rs.width = rs.height = 32;
  rs.spp = 64;
  rs.max_bounces = 1;
  rs.light_sampling = RenderSettings::LightSampling::LightsOnly;
  const double nee = covered_mean(render_frame(s, rs), "beauty").x;
  rs.light_sampling = RenderSettings::LightSampling::BsdfOnly;
  const double bsdf = covered_mean(render_frame(s, rs), "beauty").x;
  rs.light_sampling = RenderSettings::LightSampling::Mis;
  const double mis = covered_mean(render_frame(s, rs), "beauty").x;
  EXPECT_GT(nee, 0.01);
  EXPECT_NEAR(bsdf, nee, 0.04 * nee);
  EXPECT_NEAR(mis, nee, 0.02 * nee);
}

TEST(Renderer, CoatDirectLightAgreesWithEachStrategyAlone) {
  // Camera-visible skin estimates its coat's direct light with light samples plus dedicated
  // coat samples (MIS) and skips the lights its specular continuation hits: the highlight
  // (specular AOV) and the beauty agree with NEE alone and with BSDF sampling alone.
  Material skin;
  skin.kind = Material::Kind::Subsurface;
  skin.albedo = {0.7f, 0.45f, 0.35f};
  skin.mfp_mm = {2.f, 1.f, 0.6f};
  skin.roughness = 0.2f;
  Scene s = sphere_scene(skin);
  s.environment = Environment::uniform(glm::vec3(0.f));
  s.lights.push_back(key_light({-150.f, 120.f, 300.f}, {90.f, 120.f}, 6.f));
  RenderSettings rs;
  rs.width = rs.height = 32;
  rs.spp = 64;
  rs.max_bounces = 2;
  glm::dvec3 spec[3], beauty[3];
  int k = 0;
  for (auto mode : {RenderSettings::LightSampling::Mis, RenderSettings::LightSampling::LightsOnly,
                    RenderSettings::LightSampling::BsdfOnly}) {
    rs.light_sampling = mode;
    const Image img = render_frame(s, rs);
    spec[k] = covered_mean(img, "specular");
    beauty[k] = covered_mean(img, "beauty");
    ++k;
  }
  EXPECT_GT(spec[0].x, 0.001);
  EXPECT_NEAR(spec[0].x, spec[1].x, 0.03 * spec[1].x);
  EXPECT_NEAR(spec[0].x, spec[2].x, 0.15 * spec[1].x);  // BSDF sampling alone is noisy here
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(beauty[0][c], beauty[1][c], 0.03 * beauty[1][c]) << c;
  // A nearly mirror-like coat, where BSDF samples carry most of the MIS weight: counting the
  // continuation's light hits as well would about double the highlight.
  s.materials[static_cast<size_t>(surface::Part::Skin)].roughness = 0.06f;
  rs.light_sampling = RenderSettings::LightSampling::Mis;
  const double sharp_mis = covered_mean(render_frame(s, rs), "specular").x;
  rs.light_sampling = RenderSettings::LightSampling::LightsOnly;
  const double sharp_nee = covered_mean(render_frame(s, rs), "specular").x;
  EXPECT_GT(sharp_nee, 0.001);
  EXPECT_NEAR(sharp_mis, sharp_nee, 0.1 * sharp_nee);
}

TEST(Renderer, SkinUnderCloseLightsAgreesWithEachStrategyAlone) {
  // Walk exits sample every area light (up to a few; beyond, they choose one), and the path's
  // continuation from the first walk's exit weighs the lights it hits against that; the walks
  // light their exits in every sample and only the continuation chooses between the coat and
  // the walk. The subsurface light agrees with NEE alone and with BSDF sampling alone. Large,
  // close lights, so that the continuation meets them often: a wrong MIS weight (the choice's
  // pdf) or a wrong lobe weight (the exits' light scaled like the continuation) shows.
  Material skin = coloured_subsurface();
  skin.roughness = 0.3f;
  for (int lights : {3, 6}) {
    Scene s = sphere_scene(skin);
    s.environment = Environment::uniform(glm::vec3(0.f));
    for (int i = 0; i < lights; ++i) {
      const float a = 6.2832f * static_cast<float>(i) / static_cast<float>(lights);
      const float size = lights == 3 ? 220.f : 110.f;  // the panels do not overlap
      s.lights.push_back(key_light({180.f * std::cos(a), 180.f * std::sin(a), 160.f}, {size, size},
                                   i == 0 ? 4.f : 0.5f + 0.25f * static_cast<float>(i)));
    }
    RenderSettings rs;
    rs.width = rs.height = 32;
    rs.spp = 64;
    rs.max_bounces = 2;
    glm::dvec3 sss[3];
    int k = 0;
    for (auto mode : {RenderSettings::LightSampling::Mis, RenderSettings::LightSampling::LightsOnly,
                      RenderSettings::LightSampling::BsdfOnly}) {
      rs.light_sampling = mode;
      sss[k++] = covered_mean(render_frame(s, rs), "sss");
    }
    for (int c = 0; c < 3; ++c) {
      EXPECT_GT(sss[1][c], 0.01) << lights << " lights, channel " << c;
      EXPECT_NEAR(sss[0][c], sss[1][c], 0.015 * sss[1][c]) << lights << " lights, channel " << c;
      if (lights == 3) {  // (BSDF sampling alone finds the six small panels too rarely to be close)
        EXPECT_NEAR(sss[0][c], sss[2][c], 0.04 * sss[1][c]) << lights << " lights, channel " << c;
      }
    }
  }
}

TEST(Renderer, DepthAndNormalAovsOnAKnownPlane) {
  Scene s = lit_plane(50.f);
  s.meshes[0] = testing::plane({0.f, 0.f, 0.f}, {0.f, 0.f, 1.f}, 4000.f);
  s.camera.focal_mm = 50.f;
  RenderSettings rs;
  rs.width = 40;
  rs.height = 30;
  rs.spp = 4;
  rs.filter_width_px = 1e-3f;  // samples at the pixel centres
  const Image img = render_frame(s, rs);
  const ImageLayer* z = img.find("Z");
  const ImageLayer* n = img.find("N");
  ASSERT_TRUE(z && n);
  EXPECT_EQ(z->type, PixelType::Float);
  EXPECT_EQ(n->type, PixelType::Float);
  const CameraModel cam(s.camera, rs.width, rs.height);
  for (int y = 0; y < rs.height; y += 7)
    for (int x = 0; x < rs.width; x += 9) {
      const size_t i = static_cast<size_t>(y) * rs.width + x;
      // Expected: the distance along the pixel-centre ray to z = 0.
      const Ray r = cam.generate({x + 0.5f, y + 0.5f}, {0.5f, 0.5f});
      const float expected = -r.origin.z / r.dir.z;
      EXPECT_NEAR(z->pixels[i], expected, 0.05f) << x << "," << y;
      EXPECT_NEAR(n->pixels[i * 3 + 2], 1.f, 1e-5f);
      EXPECT_NEAR(n->pixels[i * 3 + 0], 0.f, 1e-5f);
    }
  EXPECT_NEAR(z->pixels[static_cast<size_t>(15) * rs.width + 20], 1000.f, 0.5f);
}

TEST(Renderer, BitIdenticalAtAnyThreadCount) {
  Scene s;
  load_default_materials(&s);
  s.meshes = testing::head_blob(0.f, 0.f, 60, 90);
  s.lights = studio_rig({0.f, 0.f, 0.f}, 230.f);
  s.camera = default_portrait_camera({0.f, 0.f, 0.f}, 230.f);
  RenderSettings rs;
  rs.width = rs.height = 40;
  rs.spp = 4;
  rs.seed = 7;
  rs.threads = 1;
  const Image one = render_frame(s, rs);
  rs.threads = 0;
  const Image all = render_frame(s, rs);
  rs.threads = 2;
  const Image three = render_frame(s, rs);
  ASSERT_EQ(one.layers.size(), all.layers.size());
  for (size_t l = 0; l < one.layers.size(); ++l) {
    EXPECT_EQ(one.layers[l].pixels, all.layers[l].pixels) << one.layers[l].name;
    EXPECT_EQ(one.layers[l].pixels, three.layers[l].pixels) << one.layers[l].name;
  }
  // Also with the final-quality (spatial split) BVH, built by one thread or by all.
  rs.final_quality = true;
  rs.threads = 1;
  const Image hq_one = render_frame(s, rs);
  rs.threads = 0;
  EXPECT_EQ(hq_one.layers[0].pixels, render_frame(s, rs).layers[0].pixels);
  // A different seed gives a different (noisy) image.
  rs.seed = 8;
  EXPECT_NE(render_frame(s, rs).layers[0].pixels, one.layers[0].pixels);
}

TEST(Renderer, SameFrameInAnotherProcess) {
  const auto file = std::filesystem::path(MIEN_BINARY_DIR) / "renderer_test_hash.txt";
  std::filesystem::remove(file);
  // The helper program render_frame_hash (render/tools/frame_hash.cpp) renders the same frame
  // in a fresh process and prints its hash, then that of the same frame sampled adaptively.
  const std::string run = std::string("'") + MIEN_FRAME_HASH_EXE + "' > '" + file.string() + "'";
  ASSERT_EQ(std::system(run.c_str()), 0);
  std::uint64_t other = 0, other_adaptive = 0;
  std::ifstream(file) >> other >> other_adaptive;
  EXPECT_NE(other, 0u);
  EXPECT_EQ(other, testing::frame_hash());
  EXPECT_EQ(other_adaptive, testing::frame_hash(0.1f));
  EXPECT_NE(other_adaptive, other);
}

TEST(Renderer, WrinkleLayerShowsTheGrooves) {
  Scene s;
  load_default_materials(&s);
  s.meshes = testing::head_blob(0.f, 0.8f, 80, 120);
  s.lights = studio_rig({0.f, 0.f, 0.f}, 230.f);
  s.camera = default_portrait_camera({0.f, 0.f, 0.f}, 230.f);
  RenderSettings rs;
  rs.width = rs.height = 48;
  rs.spp = 1;
  rs.max_bounces = 0;
  const Image img = render_frame(s, rs);
  const ImageLayer* w = img.find("wrinkle");
  ASSERT_TRUE(w);
  ASSERT_EQ(w->channels.size(), 3u);
  EXPECT_EQ(w->channels[2], "wrinkle.crease");
  EXPECT_EQ(w->channels[1], "wrinkle.fine");
  float forehead = 0.f, chin = 0.f, fine = 0.f;
  for (int x = 16; x < 32; ++x) {
    for (int y = 5; y < 12; ++y) forehead = std::max(forehead, w->pixels[(static_cast<size_t>(y) * 48 + x) * 3]);
    for (int y = 36; y < 44; ++y) chin = std::max(chin, w->pixels[(static_cast<size_t>(y) * 48 + x) * 3]);
    for (int y = 0; y < 48; ++y) fine = std::max(fine, w->pixels[(static_cast<size_t>(y) * 48 + x) * 3 + 1]);
  }
  EXPECT_GT(forehead, 0.3f);
  EXPECT_EQ(chin, 0.f);
  EXPECT_EQ(fine, 0.f);  // no fine lines in this scene

  // Fine lines (wide ones, so that a 5 mm pixel sees them) show in wrinkle.fine where they are.
  s.fine_lines = FineLines(FineLineTable::parse("age_min 20\nlogistic_width 6\ncount_age_young 20\ncount_age_old 70\n"
                                                "family band parallel c 0 0 0 0 8 -30 30 4 1 40 3 3 40 source test\n",
                                                "t.txt"),
                           {{"c", glm::vec3(0.f, -75.f, 68.f)}}, 85.f);
  const Image lined = render_frame(s, rs);
  const ImageLayer* wl = lined.find("wrinkle");
  float fine_chin = 0.f, fine_forehead = 0.f;
  for (int x = 16; x < 32; ++x) {
    for (int y = 5; y < 12; ++y) fine_forehead = std::max(fine_forehead, wl->pixels[(static_cast<size_t>(y) * 48 + x) * 3 + 1]);
    for (int y = 34; y < 46; ++y) fine_chin = std::max(fine_chin, wl->pixels[(static_cast<size_t>(y) * 48 + x) * 3 + 1]);
  }
  EXPECT_GT(fine_chin, 0.3f);
  EXPECT_EQ(fine_forehead, 0.f);
}

TEST(Renderer, WritesLayersAndMetadata) {
  Scene s = sphere_scene(diffuse(glm::vec3(0.5f)));
  RenderSettings rs;
  rs.width = 20;
  rs.height = 10;
  rs.spp = 2;
  rs.seed = 99;
  rs.frame = 12;
  const Image img = render_frame(s, rs);
  EXPECT_EQ(img.width, 20);
  for (const char* name : {"beauty", "albedo", "N", "Z", "diffuse", "specular", "sss", "wrinkle"}) {
    const ImageLayer* l = img.find(name);
    ASSERT_TRUE(l) << name;
    EXPECT_EQ(l->pixels.size(), 200u * l->channels.size());
  }
  EXPECT_EQ(img.find("beauty")->channels, (std::vector<std::string>{"R", "G", "B", "A"}));
  EXPECT_EQ(img.find("diffuse")->channels[0], "diffuse.R");
  EXPECT_EQ(img.metadata.at("mien/seed"), "99");
  EXPECT_EQ(img.metadata.at("mien/spp"), "2");
  EXPECT_EQ(img.metadata.at("mien/frame"), "12");
  EXPECT_TRUE(img.metadata.count("mien/render_seconds"));
  EXPECT_TRUE(img.matrices.count("worldToCamera"));
  EXPECT_TRUE(img.matrices.count("worldToNDC"));
}

TEST(Renderer, EmptySceneShowsTheEnvironment) {
  Scene s;
  s.environment = Environment::uniform({0.1f, 0.2f, 0.3f});
  RenderSettings rs;
  rs.width = rs.height = 8;
  rs.spp = 2;
  const Image img = render_frame(s, rs);
  const ImageLayer* b = img.find("beauty");
  for (size_t i = 0; i < 64; ++i) {
    EXPECT_FLOAT_EQ(b->pixels[i * 4 + 2], 0.3f);
    EXPECT_EQ(b->pixels[i * 4 + 3], 0.f);  // alpha: nothing hit
    EXPECT_EQ(img.find("Z")->pixels[i], 0.f);
  }
}

TEST(Renderer, RejectsImpossibleSettings) {
  Scene s = sphere_scene(diffuse(glm::vec3(0.5f)));
  RenderSettings rs;
  rs.spp = 0;
  EXPECT_THROW(render_frame(s, rs), InputError);
  rs = RenderSettings{};
  rs.camera_reflection_min = 1.f;
  EXPECT_THROW(render_frame(s, rs), InputError);
  rs = RenderSettings{};
  rs.sss_walks = 0;
  EXPECT_THROW(render_frame(s, rs), InputError);
  rs = RenderSettings{};
  rs.width = -3;
  EXPECT_THROW(render_frame(s, rs), InputError);
  rs = RenderSettings{};
  s.meshes[0].indices.push_back(1u << 30);
  s.meshes[0].indices.push_back(0);
  s.meshes[0].indices.push_back(0);
  s.meshes[0].tri_parts.push_back(surface::Part::Skin);
  EXPECT_THROW(render_frame(s, rs), std::invalid_argument);
  Scene t = sphere_scene(diffuse(glm::vec3(0.5f)));
  t.meshes[0].tri_parts[3] = static_cast<surface::Part>(200);
  EXPECT_THROW(render_frame(t, rs), std::invalid_argument);
  t = sphere_scene(diffuse(glm::vec3(0.5f)));
  t.meshes[0].P[5].x = std::nanf("");
  EXPECT_THROW(render_frame(t, rs), std::invalid_argument);
  t = sphere_scene(diffuse(glm::vec3(0.5f)));
  t.meshes[0].N.pop_back();
  EXPECT_THROW(render_frame(t, rs), std::invalid_argument);
}

}  // namespace
}  // namespace mien::render
