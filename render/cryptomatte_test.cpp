// Cryptomatte (render/cryptomatte.h): the hash and conversion rules of the specification, and
// the layers of a rendered frame decoding back to the right part through the manifest.
#include "render/cryptomatte.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <regex>

#include <gtest/gtest.h>

#include "render/film.h"
#include "render/lights.h"
#include "render/materials.h"
#include "render/renderer.h"
#include "render/test_shapes.h"

namespace mien::render {
namespace {

TEST(Cryptomatte, MurmurHash3MatchesTheSpecificationsExamples) {
  // Cryptomatte specification 1.2.0, "Example code and conversions".
  EXPECT_EQ(murmur3_32("torus"), 4053562365u);
  EXPECT_EQ(murmur3_32("\xd1\x80\xd0\xb0\xd0\xb2\xd0\xbd\xd0\xb8\xd0\xbd\xd0\xb0"), 2518896926u);  // равнина
  EXPECT_FLOAT_EQ(cryptomatte_id("torus"), -1.54943624832e+30f);
  EXPECT_FLOAT_EQ(cryptomatte_id("\xd1\x80\xd0\xb0\xd0\xb2\xd0\xbd\xd0\xb8\xd0\xbd\xd0\xb0"), -1.31926312124e-25f);
  // MurmurHash3_x86_32's own reference values (seed 0 and others), covering every tail length.
  EXPECT_EQ(murmur3_32(""), 0u);
  EXPECT_EQ(murmur3_32("", 1), 0x514e28b7u);
  EXPECT_EQ(murmur3_32("hello"), 0x248bfa47u);
  EXPECT_EQ(murmur3_32("The quick brown fox jumps over the lazy dog"), 0x2e4ff723u);
}

TEST(Cryptomatte, ConversionNeverGivesDenormalsInfinitiesOrNaN) {
  for (std::uint32_t h : {0u, 0x00000001u, 0x007fffffu, 0x80000000u, 0x7f800000u, 0x7fffffffu, 0xffffffffu}) {
    const float f = cryptomatte_float(h);
    EXPECT_TRUE(std::isnormal(f)) << std::hex << h;
    std::uint32_t bits;
    std::memcpy(&bits, &f, 4);
    EXPECT_EQ(bits & ~(1u << 23), h & ~(1u << 23)) << "only the lowest exponent bit may change";
  }
  EXPECT_EQ(cryptomatte_hex(cryptomatte_float(0x3f800000u)), "3f800000");
}

TEST(Cryptomatte, MetadataFollowsTheSpecification) {
  const auto m = cryptomatte_metadata();
  char key[9];
  std::snprintf(key, sizeof key, "%08x", murmur3_32("CryptoObject"));
  const std::string p = "cryptomatte/" + std::string(key, 7) + "/";
  EXPECT_EQ(m.at(p + "name"), "CryptoObject");
  EXPECT_EQ(m.at(p + "hash"), "MurmurHash3_32");
  EXPECT_EQ(m.at(p + "conversion"), "uint32_to_float32");
  const std::string manifest = m.at(p + "manifest");
  for (const char* name : kCryptoNames)
    EXPECT_NE(manifest.find(std::string("\"") + name + "\":\"" + cryptomatte_hex(cryptomatte_id(name)) + "\""),
              std::string::npos)
        << name;
}

// name -> ID from a manifest such as {"skin":"3f2a...","eyes":"..."}.
std::map<float, std::string> decode_manifest(const std::string& json) {
  std::map<float, std::string> out;
  const std::regex entry(R"re("([^"]+)"\s*:\s*"([0-9a-f]{8})")re");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), entry); it != std::sregex_iterator(); ++it) {
    const std::uint32_t bits = static_cast<std::uint32_t>(std::stoul((*it)[2].str(), nullptr, 16));
    float f;
    std::memcpy(&f, &bits, 4);
    out[f] = (*it)[1].str();
  }
  return out;
}

TEST(Cryptomatte, LayersOfARenderedFrameDecodeToTheRightPart) {
  // Four spheres of different parts side by side (teeth, tongue, sclera, brow-tagged skin without
  // curves), written to EXR and read back: each sphere's centre decodes to its entry with full
  // coverage, the background to nothing, and every pixel's coverages sum to its alpha.
  Scene s;
  load_default_materials(&s);
  s.brows_as_curves = false;
  const surface::Part parts[4] = {surface::Part::Teeth, surface::Part::Tongue, surface::Part::Sclera,
                                  surface::Part::Brow};
  const char* names[4] = {"teeth", "tongue", "eyes", "brows"};
  for (int k = 0; k < 4; ++k)
    s.meshes.push_back(testing::uv_sphere({-75.f + 50.f * k, 0.f, 0.f}, 20.f, parts[k]));
  s.camera.position = {0.f, 0.f, 600.f};
  s.camera.target = {0.f, 0.f, 0.f};
  s.camera.focal_mm = 85.f;
  s.lights = studio_rig({0.f, 0.f, 0.f}, 200.f);
  RenderSettings rs;
  rs.width = 96;
  rs.height = 32;
  rs.spp = 8;
  rs.max_bounces = 1;
  const auto path = std::filesystem::path(MIEN_BINARY_DIR) / "cryptomatte_test.exr";
  write_exr(path, render_frame(s, rs));
  const Image img = read_exr(path);

  std::string manifest;
  for (const auto& [k, v] : img.metadata)
    if (k.size() > 9 && k.compare(k.size() - 9, 9, "/manifest") == 0) manifest = v;
  const auto ids = decode_manifest(manifest);
  ASSERT_EQ(ids.size(), static_cast<size_t>(kCryptoEntries));
  const ImageLayer* c0 = img.find("CryptoObject00");
  const ImageLayer* c1 = img.find("CryptoObject01");
  ASSERT_TRUE(c0 && c1);
  EXPECT_EQ(c0->type, PixelType::Float);
  EXPECT_EQ(c0->channels, (std::vector<std::string>{"CryptoObject00.R", "CryptoObject00.G", "CryptoObject00.B",
                                                    "CryptoObject00.A"}));
  const ImageLayer* beauty = img.find("beauty");
  // Where each sphere's centre lands in the image.
  for (int k = 0; k < 4; ++k) {
    int px = -1;
    float best = 1e9f;
    for (int x = 0; x < rs.width; ++x) {  // the centre column of sphere k: brightest alpha run
      const float world_x = -75.f + 50.f * k;
      const float u = (static_cast<float>(x) + 0.5f) / rs.width - 0.5f;
      const float d = std::abs(u * 36.f / 85.f * 600.f - world_x);
      if (d < best) best = d, px = x;
    }
    const size_t i = static_cast<size_t>(rs.height / 2) * rs.width + static_cast<size_t>(px);
    ASSERT_EQ(beauty->pixels[i * 4 + 3], 1.f) << names[k];
    ASSERT_TRUE(ids.count(c0->pixels[i * 4])) << names[k];
    EXPECT_EQ(ids.at(c0->pixels[i * 4]), names[k]);
    EXPECT_EQ(c0->pixels[i * 4 + 1], 1.f);
    EXPECT_EQ(c0->pixels[i * 4 + 3], 0.f);
  }
  for (size_t i = 0; i < static_cast<size_t>(rs.width * rs.height); ++i) {
    const float cov = c0->pixels[i * 4 + 1] + c0->pixels[i * 4 + 3] + c1->pixels[i * 4 + 1] + c1->pixels[i * 4 + 3];
    EXPECT_NEAR(cov, beauty->pixels[i * 4 + 3], 1e-3f);
    if (c0->pixels[i * 4 + 1] > 0.f) {
      EXPECT_TRUE(ids.count(c0->pixels[i * 4]));
    } else {
      EXPECT_EQ(c0->pixels[i * 4], 0.f);
    }
    EXPECT_GE(c0->pixels[i * 4 + 1], c0->pixels[i * 4 + 3]);  // ranked by coverage
  }
  EXPECT_EQ(c0->pixels[0], 0.f);  // a corner: background, nothing
  std::filesystem::remove(path);
}

TEST(Cryptomatte, PartsMapToTheSevenEntries) {
  using surface::Part;
  EXPECT_STREQ(kCryptoNames[static_cast<size_t>(crypto_entry(Part::Lips, false, true) - 1)], "skin");
  EXPECT_STREQ(kCryptoNames[static_cast<size_t>(crypto_entry(Part::Cornea, false, true) - 1)], "eyes");
  EXPECT_STREQ(kCryptoNames[static_cast<size_t>(crypto_entry(Part::Iris, false, true) - 1)], "eyes");
  EXPECT_STREQ(kCryptoNames[static_cast<size_t>(crypto_entry(Part::Gums, false, true) - 1)], "mouth_cavity");
  EXPECT_STREQ(kCryptoNames[static_cast<size_t>(crypto_entry(Part::Brow, true, true) - 1)], "brows");
  EXPECT_STREQ(kCryptoNames[static_cast<size_t>(crypto_entry(Part::Lash, true, true) - 1)], "lashes");
  EXPECT_STREQ(kCryptoNames[static_cast<size_t>(crypto_entry(Part::Brow, false, true) - 1)], "skin");
  EXPECT_STREQ(kCryptoNames[static_cast<size_t>(crypto_entry(Part::Lash, false, false) - 1)], "lashes");
}

}  // namespace
}  // namespace mien::render
