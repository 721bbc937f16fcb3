#pragma once
// The renderer: Scene + RenderSettings -> render::Image for one frame. Builds the Embree scene,
// lights, environment and materials, then renders 16x16 tiles in parallel over TBB (in an arena
// of `threads` threads), each pixel summing its samples in index order, so the image is
// bit-identical at any thread count. Every render thread runs with flush-to-zero and
// denormals-are-zero.
//
// Adaptive sampling (RenderSettings::noise_threshold > 0): inside each tile, every pixel takes
// min_spp samples, then rounds of further samples go to the pixels not yet converged. A pixel's
// error is the standard error of its mean from its own samples' variance (the textbook standard
// error of a Monte Carlo mean, as in Mitchell 1987, "Generating Antialiased Images at Low
// Sampling Densities", used per pixel), as seen on the display: e_i^2 = mean_c s_c^2 / n /
// error_norm2(level), level = mean_c I, with s_c^2 the unbiased sample variance of its n samples
// in channel c. error_norm2 (below) weights it like the display does: T is the relative error of
// a pixel at middle grey, brighter pixels are held to less and darker ones to more relative error,
// so that the noise is even in the displayed picture rather than in relative terms. A pixel has
// converged when both its own e_i^2 and the mean of e_j^2 over its 3x3 neighbourhood inside the
// tile are below T^2: the window steadies the decision of a pixel whose few samples happen to
// agree, its own estimate keeps a noisy pixel among quiet ones (the skin's edge against the dome)
// from stopping with several times T on its neighbours' account. A pixel not converged is given
// the count its estimate asks for, n e^2 / T^2 (the error falls as 1/sqrt(n)), at least an
// eighth (4 samples) more and at most twice as many, even, up to the cap `spp`; so a pixel far
// from the target doubles (geometric rounds) and one near it takes a small step instead of
// overshooting by a fixed fraction. This replaced the two-half-buffer difference of Cycles'
// adaptive sampler (after Dammertz et al. 2009), which has one degree of freedom per channel: its
// noisy decisions left neighbouring pixels with very different counts and stopped lucky pixels
// early. Decisions use only the tile's own samples, so adaptive frames stay bit-identical at any
// thread count.
//
// Image layers: "beauty" R G B A (half, ACEScg), "albedo" albedo.R/G/B (half), "N" N.X/N.Y/N.Z
// (float, world-space shading normal at the first hit), "Z" (float, distance from the camera
// along the ray, 0 where nothing is hit), "diffuse", "specular", "sss" (half, beauty split by the
// lobe taken at the first hit), "wrinkle" wrinkle.depth (float, mm: the cage folds' relief below their
// crests at the first hit), wrinkle.fine (float, mm: the depth of the fine permanent lines there,
// render/fine_lines.h) and wrinkle.crease (float, 0..1: the cage wrinkle creases' semi-sharp
// sharpness / 10 interpolated to the hit, 0 off the crease loops; surface::RefinedMesh::crease), "spp" (float, samples the pixel took), CryptoObject00/01 (float, Cryptomatte
// ranks 0-3, render/cryptomatte.h), and with RenderSettings::variance_layer "variance" variance.R/G/B
// (float, the unbiased sample variance of one sample's beauty). Metadata: mien/seed, mien/spp (the cap when adaptive),
// mien/spp_mean, mien/noise_threshold and mien/min_spp (adaptive only), cryptomatte/*, mien/frame, mien/render_seconds,
// mien/render_cpu_seconds (sampling) and mien/frame_cpu_seconds (scene build + sampling), mien/rays,
// mien/max_bounces, mien/width, mien/height, mien/colour_space, mien/version; matrices worldToCamera and
// worldToNDC (glm column-vector convention; see render/camera.h).
#include <cstdint>
#include <functional>

#include "render/image.h"
#include "render/scene.h"

namespace mien::render {

struct RenderStats {
  double build_seconds = 0.0;   // BVH and scene set-up
  double render_seconds = 0.0;  // tiles only
  std::uint64_t rays = 0;       // closest-hit + shadow rays traced
};

// The squared scale of adaptive sampling's error at a pixel of `level` (mean of its R, G, B):
// the error is the standard error over sqrt(error_norm2(level)). The display's encoding of scene
// light (the ACES view's tone scale in the mid-tones, a 2.2-2.4 gamma) is close to a square root,
// so the noise a viewer sees goes as s / sqrt(level) (the same weighting as Cycles' adaptive
// sampler, |I - A| / sqrt(I)). Scaled by middle grey, kMiddleGrey * level, so that T is the
// relative error at middle grey; levels below kBlackLevel count as kBlackLevel, so near-black is
// not chased. Relative error (level^2) would hold the shadows to the highlights' relative
// precision, several times the samples for noise no one sees on the display: on frame 15 of the
// default scene (160x160) it took 1.4x the CPU time for the same RMSE over the face.
inline constexpr double kMiddleGrey = 0.18, kBlackLevel = 0.02;
inline double error_norm2(double level) { return kMiddleGrey * (level > kBlackLevel ? level : kBlackLevel); }

using RenderProgress = std::function<void(int done_tiles, int total_tiles, double rays)>;

// Throws InputError for impossible settings (sizes, spp, bounces) and std::invalid_argument for
// malformed meshes, lights or cameras. `progress` is called after each tile (serialised).
Image render_frame(const Scene& scene, const RenderSettings& settings,
                   const RenderProgress& progress = {}, RenderStats* stats = nullptr);

}  // namespace mien::render
