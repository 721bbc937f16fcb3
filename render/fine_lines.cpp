#include "render/fine_lines.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

#include <glm/common.hpp>

#include "core/mirror.h"
#include "core/error.h"
#include "core/files.h"
#include "core/lines.h"
#include "core/math.h"

namespace mien::render {

namespace {

// A fixed pseudo-random number in [0, 1) per (family, side, line).
float hash01(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  std::uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u ^ (c + 0x165667B1u) * 0xC2B2AE3Du;
  h ^= h >> 15; h *= 0x2C1B3C6Du; h ^= h >> 12; h *= 0x297A2D39u; h ^= h >> 15;
  return static_cast<float>(h >> 8) / 16777216.f;
}

}  // namespace

const FineLineFamily* FineLineTable::find(const std::string& name) const {
  for (const auto& f : families)
    if (f.name == name) return &f;
  return nullptr;
}

float FineLineTable::depth(const FineLineFamily& f, float age) const {
  const float s0 = logistic((age_min - f.a50) / logistic_width);
  const float s = logistic((age - f.a50) / logistic_width);
  return f.dmax_mm * std::max(0.f, (s - s0) / (1.f - s0));
}

int FineLineTable::count(const FineLineFamily& f, float age) const {
  const float t = std::clamp((age - count_age_young) / (count_age_old - count_age_young), 0.f, 1.f);
  return std::max(1, static_cast<int>(std::lround(f.count_young + (f.count_old - f.count_young) * t)));
}

FineLineTable FineLineTable::parse(std::string_view text, const std::string& file) {
  FineLineTable t;
  LineReader in(std::string(text), file);
  bool seen[4] = {false, false, false, false};
  for (mien::Line l; in.next(l);) {
    const Token& key = l.next("key");
    auto next = [&](const char* what) { return l.real(what, -1e6f, 1e6f); };
    if (key.text == "age_min") { t.age_min = l.real("age_min", 0.f, 130.f); seen[0] = true; }
    else if (key.text == "logistic_width") { t.logistic_width = l.real("logistic_width", 1e-3f, 1e3f); seen[1] = true; }
    else if (key.text == "count_age_young") { t.count_age_young = l.real("count_age_young", 0.f, 130.f); seen[2] = true; }
    else if (key.text == "count_age_old") { t.count_age_old = l.real("count_age_old", 0.f, 130.f); seen[3] = true; }
    else if (key.text == "family") {
      // family NAME fan|parallel|arc LANDMARK ox oy oz a0 a1 r0 r1 width dmax a50 young old zwindow source TEXT
      FineLineFamily f;
      const Token& name = l.next("NAME");
      f.name = name.text;
      if (t.find(f.name)) l.fail(name, "family '" + f.name + "' is defined twice");
      const Token& kind = l.next("fan, parallel or arc");
      if (kind.text == "fan") f.kind = FineLineFamily::Kind::Fan;
      else if (kind.text == "parallel") f.kind = FineLineFamily::Kind::Parallel;
      else if (kind.text == "arc") f.kind = FineLineFamily::Kind::Arc;
      else l.fail(kind, "unknown family kind '" + kind.text + "' (fan, parallel, arc)");
      f.landmark = l.next("LANDMARK").text;
      f.offset.x = next("ox");
      f.offset.y = next("oy");
      f.offset.z = next("oz");
      f.a0 = next("a0"); f.a1 = next("a1"); f.r0 = next("r0");
      const size_t r1 = l.position();  // (its token, once read)
      f.r1 = next("r1");
      f.width_mm = l.real("width", 1e-3f, 1e3f);
      f.dmax_mm = l.real("dmax", 0.f, 1e3f);
      f.a50 = next("a50");
      f.count_young = l.real("count young", 0.f, 1e4f);
      f.count_old = l.real("count old", 0.f, 1e4f);
      f.z_window_mm = l.real("z window", 1e-3f, 1e4f);
      if (!(f.r1 > f.r0)) l.fail(l[r1], "r1 must exceed r0");
      const Token& src = l.next("source TEXT");
      if (src.text != "source") l.fail(src, "expected 'source TEXT' at the end, got '" + src.text + "'");
      f.source = l.rest("the source text after 'source'");
      t.families.push_back(std::move(f));
    } else {
      l.fail(key, "unknown key '" + key.text + "'");
    }
    l.end();
  }
  for (int i = 0; i < 4; ++i)
    if (!seen[i]) in.fail_at_end("missing age_min, logistic_width, count_age_young or count_age_old");
  if (!(t.count_age_old > t.count_age_young)) in.fail_at_end("count_age_old must exceed count_age_young");
  return t;
}

FineLineTable FineLineTable::load(const std::filesystem::path& path) { return parse(read_text_file(path), path.string()); }
FineLineTable FineLineTable::load_default() { return load(data_file("tables/fine_lines.txt")); }

FineLines::FineLines(const FineLineTable& table, const std::map<std::string, glm::vec3>& landmarks, float age) {
  for (size_t fi = 0; fi < table.families.size(); ++fi) {
    const FineLineFamily& f = table.families[fi];
    const float D = table.depth(f, age);
    if (D <= 1e-4f) continue;
    const int n = table.count(f, age);
    std::vector<std::pair<std::string, float>> sides{{f.landmark, 1.f}};
    if (!right_twin(f.landmark).empty()) sides.emplace_back(right_twin(f.landmark), -1.f);
    for (size_t si = 0; si < sides.size(); ++si) {
      const auto it = landmarks.find(sides[si].first);
      if (it == landmarks.end()) throw std::out_of_range("fine lines: no landmark '" + sides[si].first + "'");
      const float sx = sides[si].second;
      const glm::vec3 c = it->second + f.offset * glm::vec3(sx, 1.f, 1.f);
      for (int i = 0; i < n; ++i) {
        const float u = n == 1 ? 0.5f : static_cast<float>(i) / static_cast<float>(n - 1);
        const float j0 = hash01(static_cast<std::uint32_t>(fi), static_cast<std::uint32_t>(si), static_cast<std::uint32_t>(i));
        const float j1 = hash01(static_cast<std::uint32_t>(fi) + 17u, static_cast<std::uint32_t>(si), static_cast<std::uint32_t>(i));
        Line l;
        l.family = static_cast<int>(fi);
        l.depth = D * (0.75f + 0.25f * j0);
        l.width = f.width_mm;
        l.zc = c.z;
        l.zwin = f.z_window_mm;
        const float len = f.r0 + (f.r1 - f.r0) * (0.75f + 0.25f * j1);
        if (f.kind == FineLineFamily::Kind::Fan) {
          const float a = (f.a0 + (f.a1 - f.a0) * u) * kDeg;
          const glm::vec3 d{sx * std::cos(a), std::sin(a), 0.f};
          l.a = c + f.r0 * d;
          l.b = c + len * d;
        } else if (f.kind == FineLineFamily::Kind::Parallel) {
          const float a = f.a0 * kDeg;
          const glm::vec3 d{sx * std::cos(a), std::sin(a), 0.f}, q{-sx * std::sin(a), std::cos(a), 0.f};
          const float o = n == 1 ? 0.f : -f.a1 + 2.f * f.a1 * (static_cast<float>(i) + 0.5f) / static_cast<float>(n);
          l.a = c + o * q + f.r0 * d;
          l.b = c + o * q + (f.r0 + (f.r1 - f.r0) * (0.8f + 0.2f * j1)) * d;
        } else {
          l.arc = true;
          l.a = c;
          l.radius = n == 1 ? 0.5f * (f.r0 + f.r1) : f.r0 + (f.r1 - f.r0) * u;
          // Mirror the angles for the right side: a -> 180 - a.
          const float a0 = f.a0 * kDeg, a1 = f.a1 * kDeg;
          l.ang0 = sx > 0.f ? a0 : kPi - a1;
          l.ang1 = sx > 0.f ? a1 : kPi - a0;
        }
        if (l.arc) {
          l.lo = l.a - glm::vec3(l.radius + l.width);
          l.hi = l.a + glm::vec3(l.radius + l.width);
        } else {
          l.lo = glm::min(l.a, l.b) - glm::vec3(l.width);
          l.hi = glm::max(l.a, l.b) + glm::vec3(l.width);
        }
        l.lo.z = l.zc - l.zwin;
        l.hi.z = l.zc + l.zwin;
        lo_ = glm::min(lo_, l.lo);
        hi_ = glm::max(hi_, l.hi);
        max_depth_ = std::max(max_depth_, l.depth);
        min_width_ = std::min(min_width_, l.width);
        lines_.push_back(l);
      }
    }
  }
  build_grid();
}

void FineLines::build_grid() {
  if (lines_.empty()) return;
  cell_ = 2.f;
  nx_ = std::max(1, static_cast<int>(std::ceil((hi_.x - lo_.x) / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil((hi_.y - lo_.y) / cell_)));
  std::vector<std::uint32_t> count(static_cast<size_t>(nx_) * ny_ + 1, 0);
  auto range = [&](const Line& l, int& x0, int& x1, int& y0, int& y1) {
    x0 = std::clamp(static_cast<int>(std::floor((l.lo.x - lo_.x) / cell_)), 0, nx_ - 1);
    x1 = std::clamp(static_cast<int>(std::floor((l.hi.x - lo_.x) / cell_)), 0, nx_ - 1);
    y0 = std::clamp(static_cast<int>(std::floor((l.lo.y - lo_.y) / cell_)), 0, ny_ - 1);
    y1 = std::clamp(static_cast<int>(std::floor((l.hi.y - lo_.y) / cell_)), 0, ny_ - 1);
  };
  for (const Line& l : lines_) {
    int x0, x1, y0, y1;
    range(l, x0, x1, y0, y1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) ++count[static_cast<size_t>(y) * nx_ + x];
  }
  cell_start_.assign(count.size(), 0);
  for (size_t k = 1; k < count.size(); ++k) cell_start_[k] = cell_start_[k - 1] + count[k - 1];
  cell_lines_.assign(cell_start_.back(), 0);
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::uint32_t i = 0; i < lines_.size(); ++i) {  // ascending: each cell keeps table order
    int x0, x1, y0, y1;
    range(lines_[i], x0, x1, y0, y1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cell_lines_[fill[static_cast<size_t>(y) * nx_ + x]++] = i;
  }
}

int FineLines::cell_of(float x, float y) const {
  if (nx_ == 0 || !(x >= lo_.x && y >= lo_.y && x <= hi_.x && y <= hi_.y)) return -1;
  const int cx = std::min(nx_ - 1, static_cast<int>((x - lo_.x) / cell_));
  const int cy = std::min(ny_ - 1, static_cast<int>((y - lo_.y) / cell_));
  return cy * nx_ + cx;
}

float FineLines::depth_in_cell(const glm::vec3& p) const {
  if (!near(p)) return 0.f;
  const int c = cell_of(p.x, p.y);
  if (c < 0) return 0.f;
  float d = 0.f;
  for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) d += line_depth(lines_[cell_lines_[k]], p);
  return d;
}

bool FineLines::near(const glm::vec3& p) const {
  return p.x >= lo_.x && p.y >= lo_.y && p.z >= lo_.z && p.x <= hi_.x && p.y <= hi_.y && p.z <= hi_.z;
}

bool FineLines::line_near(const Line& l, const glm::vec3& p, float pad) const {
  if (p.x < l.lo.x - pad || p.y < l.lo.y - pad || p.z < l.lo.z - pad || p.x > l.hi.x + pad || p.y > l.hi.y + pad ||
      p.z > l.hi.z + pad)
    return false;
  float u = 0.f, along = 0.f, len = 0.f;
  if (l.arc) {
    const float dx = p.x - l.a.x, dy = p.y - l.a.y;
    u = std::sqrt(dx * dx + dy * dy) - l.radius;
    float ang = std::atan2(dy, dx);
    if (ang < l.ang0 - 1.f) ang += 2.f * 3.14159265f;
    len = l.radius * (l.ang1 - l.ang0);
    along = (ang - l.ang0) * l.radius;
  } else {
    const float ex = l.b.x - l.a.x, ey = l.b.y - l.a.y;
    len = std::sqrt(ex * ex + ey * ey);
    const float px = p.x - l.a.x, py = p.y - l.a.y;
    along = (px * ex + py * ey) / len;
    u = (px * ey - py * ex) / len;
  }
  return std::fabs(u) < l.width + pad && along > -pad && along < len + pad;
}

bool FineLines::near_line_brute(const glm::vec3& p, float pad) const {
  if (p.x < lo_.x - pad || p.y < lo_.y - pad || p.z < lo_.z - pad || p.x > hi_.x + pad || p.y > hi_.y + pad || p.z > hi_.z + pad)
    return false;
  for (const Line& l : lines_)
    if (line_near(l, p, pad)) return true;
  return false;
}

bool FineLines::near_line(const glm::vec3& p, float pad) const {
  if (p.x < lo_.x - pad || p.y < lo_.y - pad || p.z < lo_.z - pad || p.x > hi_.x + pad || p.y > hi_.y + pad || p.z > hi_.z + pad)
    return false;
  // A line passes the box test only if its box overlaps [p - pad, p + pad], so only the cells
  // that square covers can hold it.
  const int x0 = std::clamp(static_cast<int>(std::floor((p.x - pad - lo_.x) / cell_)), 0, nx_ - 1);
  const int x1 = std::clamp(static_cast<int>(std::floor((p.x + pad - lo_.x) / cell_)), 0, nx_ - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor((p.y - pad - lo_.y) / cell_)), 0, ny_ - 1);
  const int y1 = std::clamp(static_cast<int>(std::floor((p.y + pad - lo_.y) / cell_)), 0, ny_ - 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const int c = y * nx_ + x;
      for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k)
        if (line_near(lines_[cell_lines_[k]], p, pad)) return true;
    }
  return false;
}

float FineLines::line_depth(const Line& l, const glm::vec3& p) const {
  if (p.x < l.lo.x || p.y < l.lo.y || p.z < l.lo.z || p.x > l.hi.x || p.y > l.hi.y || p.z > l.hi.z) return 0.f;
  float u = 0.f, t = 0.f;
  if (l.arc) {
    const float dx = p.x - l.a.x, dy = p.y - l.a.y;
    u = std::sqrt(dx * dx + dy * dy) - l.radius;
    float ang = std::atan2(dy, dx);
    if (ang < l.ang0 - 1.f) ang += 2.f * kPi;
    t = (ang - l.ang0) / (l.ang1 - l.ang0);
  } else {
    const float ex = l.b.x - l.a.x, ey = l.b.y - l.a.y;
    const float len2 = ex * ex + ey * ey;
    const float px = p.x - l.a.x, py = p.y - l.a.y;
    t = (px * ex + py * ey) / len2;
    u = (px * ey - py * ex) / std::sqrt(len2);
  }
  if (t <= 0.f || t >= 1.f || std::fabs(u) >= l.width) return 0.f;
  const float s = 1.f - (u / l.width) * (u / l.width);
  const float taper = smoothstep(0.f, 0.25f, t) * smoothstep(1.f, 0.6f, t);
  const float zw = 1.f - smoothstep(0.6f * l.zwin, l.zwin, std::fabs(p.z - l.zc));
  return l.depth * s * s * taper * zw;
}

float FineLines::depth_brute(const glm::vec3& p) const {
  if (lines_.empty() || !near(p)) return 0.f;
  float d = 0.f;
  for (const Line& l : lines_) d += line_depth(l, p);
  return d;
}

float FineLines::depth(const glm::vec3& p, glm::vec3* grad) const {
  if (lines_.empty() || !near(p)) {
    if (grad) *grad = glm::vec3(0.f);
    return 0.f;
  }
  const float d = depth_in_cell(p);
  if (grad) {
    const float h = 0.25f * min_width_;
    glm::vec3 g(0.f);
    for (int k = 0; k < 3; ++k) {
      glm::vec3 a = p, b = p;
      a[k] += h;
      b[k] -= h;
      g[k] = (depth_in_cell(a) - depth_in_cell(b)) / (2.f * h);
    }
    *grad = g;
  }
  return d;
}

float FineLines::family_depth(size_t family, const glm::vec3& p) const {
  const int c = near(p) ? cell_of(p.x, p.y) : -1;
  if (c < 0) return 0.f;
  float d = 0.f;
  for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
    const Line& l = lines_[cell_lines_[k]];
    if (static_cast<size_t>(l.family) == family) d += line_depth(l, p);
  }
  return d;
}

}  // namespace mien::render
