#include "render/skin_ageing.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/files.h"
#include "core/lines.h"

namespace mien::render {

namespace {

const std::map<std::string, float SkinParams::*>& fields() {
  static const std::map<std::string, float SkinParams::*> f{
      {"epidermis_mm", &SkinParams::epidermis_mm},
      {"sss_scale", &SkinParams::sss_scale},
      {"melanin", &SkinParams::melanin},
      {"lentigo_amount", &SkinParams::lentigo_amount},
      {"haemoglobin", &SkinParams::haemoglobin},
      {"haemoglobin_cheek", &SkinParams::haemoglobin_cheek},
      {"haemoglobin_nose", &SkinParams::haemoglobin_nose},
      {"haemoglobin_lips", &SkinParams::haemoglobin_lips},
      {"roughness", &SkinParams::roughness},
      {"roughness_tzone", &SkinParams::roughness_tzone},
      {"roughness_lips", &SkinParams::roughness_lips},
      {"pore_scale_mm", &SkinParams::pore_scale_mm},
      {"pore_depth", &SkinParams::pore_depth},
      {"texture_depth", &SkinParams::texture_depth},
      {"hair_grey", &SkinParams::hair_grey},
      {"brow_density_per_mm2", &SkinParams::brow_density_per_mm2},
      {"lash_density_per_mm2", &SkinParams::lash_density_per_mm2},
      {"lash_length_mm", &SkinParams::lash_length_mm},
  };
  return f;
}

}  // namespace

float SkinAgeingRow::change(float age) const {
  const float c = std::min(limit, std::fabs(rate) * std::max(0.f, age - onset));
  return rate < 0.f ? -c : c;
}

const std::vector<std::string>& skin_ageing_params() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [k, v] : fields()) n.push_back(k);
    return n;
  }();
  return names;
}

const SkinAgeingRow* SkinAgeing::find(const std::string& param) const {
  for (const auto& r : rows)
    if (r.param == param) return &r;
  return nullptr;
}

SkinAgeing SkinAgeing::parse(std::string_view text, const std::string& file) {
  SkinAgeing t;
  LineReader in(std::string(text), file);
  for (Line l; in.next(l);) {
    const Token& param = l.next("PARAM");
    if (!fields().count(param.text)) l.fail(param, "unknown skin parameter '" + param.text + "'");
    if (t.find(param.text)) l.fail(param, "'" + param.text + "' is given twice");
    SkinAgeingRow r;
    r.param = param.text;
    const Token& kind = l.next("scale or add");
    if (kind.text == "scale") r.scale = true;
    else if (kind.text == "add") r.scale = false;
    else l.fail(kind, "unknown change '" + kind.text + "' (scale, add)");
    r.onset = l.real("onset age", 0.f, 130.f);
    r.rate = l.real("rate", -1e6f, 1e6f);
    const size_t limit = l.position();  // (its token, once read)
    r.limit = l.real("limit", 0.f, 1e6f);
    if (r.scale && r.rate < 0.f && r.limit >= 1.f) l.fail(l[limit], "limit must be below 1 for a shrinking scale");
    const Token& word = l.next("source TEXT");
    if (word.text != "source") l.fail(word, "expected 'source TEXT', got '" + word.text + "'");
    const std::string source = l.rest("the source text after 'source'");
    r.source = source;
    t.rows.push_back(std::move(r));
  }
  return t;
}

SkinAgeing SkinAgeing::load(const std::filesystem::path& path) { return parse(read_text_file(path), path.string()); }

SkinAgeing SkinAgeing::load_default() { return load(data_file("tables/skin_ageing.txt")); }

void age_skin(SkinParams* skin, const SkinAgeing& table, float age) {
  for (const SkinAgeingRow& r : table.rows) {
    float& v = skin->*fields().at(r.param);
    const float c = r.change(age);
    v = r.scale ? v * (1.f + c) : v + c;
  }
  skin->lentigo_amount = std::clamp(skin->lentigo_amount, 0.f, 1.f);
  skin->hair_grey = std::clamp(skin->hair_grey, 0.f, 1.f);
}

}  // namespace mien::render
