#include "tracker/appearance/appearance_model.h"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/error_context.h"
#include "core/json.h"
#include "core/text.h"
#include "tracker/build/tsv_table.h"

namespace plavis::tracker {
namespace fs = std::filesystem;
using core::Json;

namespace {

constexpr const char* kFormat = "plavis-appearance-model-1";

/// Shortest decimal text that reads back to the same float.
std::string FloatText(float v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

float ParseFloat(const TsvTable& t, std::size_t row, const std::string& column) {
  const std::string& s = t.At(row, column);
  float v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
    t.Fail(row, column, "expected a finite number, got '" + s + "'");
  return v;
}

// Little-endian float32 arrays (byte-swapped on a big-endian host).
std::string FloatBytes(const float* data, std::size_t count) {
  std::string out(count * 4, '\0');
  if (count > 0) std::memcpy(out.data(), data, count * 4);  // data may be null when empty
  if constexpr (std::endian::native == std::endian::big) {
    for (std::size_t i = 0; i < out.size(); i += 4)
      std::swap(out[i], out[i + 3]), std::swap(out[i + 1], out[i + 2]);
  }
  return out;
}
void ReadFloats(const fs::path& path, std::size_t count, float* out) {
  std::string bytes = core::ReadFile(path);
  if (bytes.size() != count * 4) {
    throw core::InputError(core::Format("%s: %zu bytes, expected %zu (%zu float32 values)",
                                        path.string().c_str(), bytes.size(), count * 4, count));
  }
  if constexpr (std::endian::native == std::endian::big) {
    for (std::size_t i = 0; i < bytes.size(); i += 4)
      std::swap(bytes[i], bytes[i + 3]), std::swap(bytes[i + 1], bytes[i + 2]);
  }
  std::memcpy(out, bytes.data(), bytes.size());
  for (std::size_t i = 0; i < count; ++i) {
    if (!std::isfinite(out[i]))
      throw core::InputError(core::Format("%s: value %zu is not finite", path.string().c_str(), i));
  }
}

/// appearance.json with its field checks.
class Meta {
 public:
  explicit Meta(const fs::path& path) : name_(path.string()) {
    json_ = core::ParseJson(core::ReadFile(path), name_);
    if (!json_.is_object()) throw core::InputError(name_ + ": expected a JSON object");
  }
  const Json& Field(const Json& object, const std::string& key, const std::string& where) const {
    if (!object.contains(key))
      throw core::InputError(name_ + ": missing field '" + where + key + "'");
    return object[key];
  }
  std::string String(const Json& o, const std::string& key, const std::string& where = "") const {
    const Json& v = Field(o, key, where);
    if (!v.is_string()) Fail(where + key, "a string");
    return v.get<std::string>();
  }
  double Number(const Json& o, const std::string& key, const std::string& where = "") const {
    const Json& v = Field(o, key, where);
    if (!v.is_number() || !std::isfinite(v.get<double>())) Fail(where + key, "a finite number");
    return v.get<double>();
  }
  int Integer(const Json& o, const std::string& key, const std::string& where = "") const {
    const Json& v = Field(o, key, where);
    if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > (1 << 30))
      Fail(where + key, "a non-negative integer");
    return v.get<int>();
  }
  [[noreturn]] void Fail(const std::string& field, const std::string& expected) const {
    throw core::InputError(name_ + ": field '" + field + "': expected " + expected);
  }
  const Json& json() const { return json_; }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  Json json_;
};

/// The fields common to the four kinds; checks them against the shape model.
void ReadCommon(const Meta& meta, const ShapeModel& shape, bool texture, AppearanceKind* kind,
                std::string* look, std::vector<std::string>* parameters, std::string* reference) {
  const Json& j = meta.json();
  if (meta.String(j, "format") != kFormat) meta.Fail("format", std::string("\"") + kFormat + "\"");
  *kind = ParseAppearanceKind(meta.String(j, "kind"), meta.name() + ": field 'kind'");
  if (IsTextureKind(*kind) != texture)
    meta.Fail("kind", texture ? "tex_lin or tex_cst" : "la_lin or la_cst");
  *look = meta.String(j, "look");
  const Json& p = meta.Field(j, "parameters", "");
  if (!p.is_array()) meta.Fail("parameters", "an array of names");
  parameters->clear();
  for (const Json& name : p) {
    if (!name.is_string()) meta.Fail("parameters", "an array of names");
    parameters->push_back(name.get<std::string>());
  }
  if (*parameters != shape.parameter_names())
    meta.Fail("parameters", "the shape model's parameters (" +
                                std::to_string(shape.parameter_names().size()) +
                                " names in its order)");
  *reference = meta.String(j, "reference_viseme");
}

Json CommonJson(AppearanceKind kind, const std::string& look,
                const std::vector<std::string>& parameters, const std::string& reference) {
  Json j;
  j["format"] = kFormat;
  j["kind"] = AppearanceKindName(kind);
  j["look"] = look;
  j["parameters"] = parameters;
  j["reference_viseme"] = reference;
  return j;
}

const char* TruncationName(TruncationRule r) {
  return r == TruncationRule::kThesis ? "thesis" : "gaussian_mass";
}

}  // namespace

const char* AppearanceKindName(AppearanceKind kind) {
  switch (kind) {
    case AppearanceKind::kTexLin:
      return "tex_lin";
    case AppearanceKind::kTexCst:
      return "tex_cst";
    case AppearanceKind::kLaLin:
      return "la_lin";
    case AppearanceKind::kLaCst:
      return "la_cst";
  }
  return "?";
}

AppearanceKind ParseAppearanceKind(const std::string& name, const std::string& what) {
  for (const AppearanceKind k : {AppearanceKind::kTexLin, AppearanceKind::kTexCst,
                                 AppearanceKind::kLaLin, AppearanceKind::kLaCst}) {
    if (name == AppearanceKindName(k)) return k;
  }
  throw core::InputError(what + ": '" + name + "', expected tex_lin, tex_cst, la_lin or la_cst");
}

void TextureModel::Predict(const Eigen::VectorXd& alpha, float* out) const {
  Eigen::Map<Eigen::VectorXf> t(out, t0.size());
  t = t0;
  for (Eigen::Index k = 0; k < mt.cols(); ++k) t += static_cast<float>(alpha(k)) * mt.col(k);
}

void LocalAppearanceModel::Predict(const Eigen::VectorXd& alpha, float* out) const {
  Eigen::Map<Eigen::VectorXf> d(out, la0.size());
  d = la0;
  for (Eigen::Index k = 0; k < mla.cols(); ++k) d += static_cast<float>(alpha(k)) * mla.col(k);
}

void SaveTextureModel(const TextureModel& model, const fs::path& dir) {
  fs::create_directories(dir);
  const TextureSpace& s = model.space;
  Json j = CommonJson(model.kind, model.look, model.parameters, model.reference_viseme);
  j["texture"] = {{"texel_mm", s.texel_mm},
                  {"width", s.width},
                  {"height", s.height},
                  {"x0", s.x0},
                  {"y0", s.y0},
                  {"texels", s.texel_count()},
                  {"triangles", s.triangles.size()},
                  {"sampling", TextureSamplingName(model.sampling)},
                  {"channels", {"R", "G", "B"}}};
  Json planes = Json::array({"T0"});
  for (Eigen::Index k = 0; k < model.mt.cols(); ++k) planes.push_back(model.parameters[k]);
  j["data"] = {{"file", "texture.f32"},
               {"type", "float32"},
               {"byte_order", "little"},
               {"layout", "planes x texels x channels (R, G, B), texel order of texels.tsv"},
               {"planes", planes}};
  core::WriteFileAtomically(dir / "appearance.json", j.dump(2) + "\n");

  std::string t = "col\trow\ti\tj\tk\tw0\tw1\tw2\tvalid\n";
  for (int x = 0; x < s.texel_count(); ++x) {
    const auto& tri = s.triangles[s.triangle[x]];
    t += std::to_string(s.col[x]) + "\t" + std::to_string(s.row[x]) + "\t" +
         std::to_string(tri[0]) + "\t" + std::to_string(tri[1]) + "\t" + std::to_string(tri[2]);
    for (int c = 0; c < 3; ++c) t += "\t" + FloatText(s.weights[3 * x + c]);
    t += model.valid[x] ? "\t1\n" : "\t0\n";
  }
  core::WriteFileAtomically(dir / "texels.tsv", t);

  std::string bytes = FloatBytes(model.t0.data(), model.t0.size());
  bytes += FloatBytes(model.mt.data(), model.mt.size());  // column-major: plane k contiguous
  core::WriteFileAtomically(dir / "texture.f32", bytes);
}

TextureModel LoadTextureModel(const fs::path& dir, const ShapeModel& shape) {
  const Meta meta(dir / "appearance.json");
  TextureModel m;
  ReadCommon(meta, shape, true, &m.kind, &m.look, &m.parameters, &m.reference_viseme);
  const Json& tex = meta.Field(meta.json(), "texture", "");
  TextureSpace& s = m.space;
  s.texel_mm = meta.Number(tex, "texel_mm", "texture.");
  s.width = meta.Integer(tex, "width", "texture.");
  s.height = meta.Integer(tex, "height", "texture.");
  s.x0 = meta.Number(tex, "x0", "texture.");
  s.y0 = meta.Number(tex, "y0", "texture.");
  s.point_count = shape.point_count();
  const int texels = meta.Integer(tex, "texels", "texture.");
  m.sampling = ParseTextureSampling(meta.String(tex, "sampling", "texture."),
                                    meta.name() + ": field 'texture.sampling'");

  const TsvTable table(dir / "texels.tsv",
                       {"col", "row", "i", "j", "k", "w0", "w1", "w2", "valid"});
  if (static_cast<int>(table.size()) != texels) {
    throw core::InputError(core::Format("%s: %zu texels, expected %d (appearance.json)",
                                        table.name().c_str(), table.size(), texels));
  }
  std::map<std::array<int, 3>, int> seen;
  for (std::size_t r = 0; r < table.size(); ++r) {
    const long long col = table.Integer(r, "col"), row = table.Integer(r, "row");
    if (col < 0 || col >= s.width) table.Fail(r, "col", "outside the grid's width");
    if (row < 0 || row >= s.height) table.Fail(r, "row", "outside the grid's height");
    std::array<int, 3> tri;
    for (int c = 0; c < 3; ++c) {
      const std::string column(1, "ijk"[c]);
      const long long v = table.Integer(r, column);
      if (v < 0 || v >= shape.point_count())
        table.Fail(r, column,
                   "expected a point index in [0, " + std::to_string(shape.point_count()) + ")");
      tri[c] = static_cast<int>(v);
    }
    if (s.triangles.empty() || s.triangles.back() != tri) {
      if (!seen.emplace(tri, static_cast<int>(s.triangles.size())).second)
        table.Fail(r, "i", "texels of one triangle must be consecutive");
      s.triangles.push_back(tri);
      s.triangle_begin.push_back(static_cast<std::int32_t>(r));
    }
    float sum = 0;
    for (int c = 0; c < 3; ++c) {
      const float w = ParseFloat(table, r, "w" + std::to_string(c));
      s.weights.push_back(w);
      sum += w;
    }
    if (std::abs(sum - 1) > 1e-4f) table.Fail(r, "w0", "barycentric weights must sum to 1");
    const long long valid = table.Integer(r, "valid");
    if (valid != 0 && valid != 1) table.Fail(r, "valid", "expected 0 or 1");
    s.col.push_back(static_cast<std::int32_t>(col));
    s.row.push_back(static_cast<std::int32_t>(row));
    s.triangle.push_back(static_cast<std::int32_t>(s.triangles.size() - 1));
    m.valid.push_back(static_cast<std::uint8_t>(valid));
  }
  s.triangle_begin.push_back(s.texel_count());

  const Json& data = meta.Field(meta.json(), "data", "");
  const Json& planes = meta.Field(data, "planes", "data.");
  const std::size_t expected_planes =
      m.kind == AppearanceKind::kTexLin ? 1 + m.parameters.size() : 1;
  if (!planes.is_array() || planes.size() != expected_planes)
    meta.Fail("data.planes", std::to_string(expected_planes) + " names (T0 then the parameters)");
  if (meta.String(data, "file", "data.") != "texture.f32")
    meta.Fail("data.file", "\"texture.f32\"");
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(texels);
  std::vector<float> all(static_cast<std::size_t>(n) * expected_planes);
  ReadFloats(dir / "texture.f32", all.size(), all.data());
  m.t0 = Eigen::Map<Eigen::VectorXf>(all.data(), n);
  m.mt = Eigen::Map<Eigen::MatrixXf>(all.data() + n, n,
                                     static_cast<Eigen::Index>(expected_planes - 1));
  return m;
}

void SaveLocalAppearanceModel(const LocalAppearanceModel& model, const fs::path& dir) {
  fs::create_directories(dir);
  Json j = CommonJson(model.kind, model.look, model.parameters, model.reference_viseme);
  const LocalFilterOptions& f = model.filter;
  j["local"] = {
      {"sigma_px", f.sigma_px},
      {"px_per_mm", model.px_per_mm},
      {"truncation_error", f.truncation_error},
      {"truncation", TruncationName(f.truncation)},
      {"filter_size", MakeGaussianTaps(f.sigma_px, f.truncation_error, f.truncation).size()},
      {"colour", {{"a_r", f.colour.a_r}, {"a_g", f.colour.a_g}, {"a_b", f.colour.a_b}}},
      {"components", kDescriptorNames},
      {"points", model.points.size()}};
  j["data"] = {{"file", "descriptors.tsv"}};
  core::WriteFileAtomically(dir / "appearance.json", j.dump(2) + "\n");

  std::string t = "point\tindex\tcomponent\tLA0";
  for (Eigen::Index k = 0; k < model.mla.cols(); ++k) t += "\t" + model.parameters[k];
  t += "\n";
  for (std::size_t p = 0; p < model.points.size(); ++p) {
    for (int c = 0; c < kDescriptorSize; ++c) {
      const Eigen::Index row = kDescriptorSize * static_cast<Eigen::Index>(p) + c;
      t += model.point_names[p] + "\t" + std::to_string(model.points[p]) + "\t" +
           kDescriptorNames[c] + "\t" + FloatText(model.la0(row));
      for (Eigen::Index k = 0; k < model.mla.cols(); ++k) t += "\t" + FloatText(model.mla(row, k));
      t += "\n";
    }
  }
  core::WriteFileAtomically(dir / "descriptors.tsv", t);
}

LocalAppearanceModel LoadLocalAppearanceModel(const fs::path& dir, const ShapeModel& shape) {
  const Meta meta(dir / "appearance.json");
  LocalAppearanceModel m;
  ReadCommon(meta, shape, false, &m.kind, &m.look, &m.parameters, &m.reference_viseme);
  const Json& local = meta.Field(meta.json(), "local", "");
  m.filter.sigma_px = meta.Number(local, "sigma_px", "local.");
  m.px_per_mm = meta.Number(local, "px_per_mm", "local.");
  m.filter.truncation_error = meta.Number(local, "truncation_error", "local.");
  const std::string rule = meta.String(local, "truncation", "local.");
  if (rule == "thesis") {
    m.filter.truncation = TruncationRule::kThesis;
  } else if (rule == "gaussian_mass") {
    m.filter.truncation = TruncationRule::kGaussianMass;
  } else {
    meta.Fail("local.truncation", "\"thesis\" or \"gaussian_mass\"");
  }
  const Json& colour = meta.Field(local, "colour", "local.");
  m.filter.colour.a_r = meta.Number(colour, "a_r", "local.colour.");
  m.filter.colour.a_g = meta.Number(colour, "a_g", "local.colour.");
  m.filter.colour.a_b = meta.Number(colour, "a_b", "local.colour.");
  core::WithContext(meta.name() + ": ", [&] { m.filter.Check(); });
  const int points = meta.Integer(local, "points", "local.");

  const bool linear = m.kind == AppearanceKind::kLaLin;
  std::vector<std::string> required = {"point", "index", "component", "LA0"};
  if (linear) required.insert(required.end(), m.parameters.begin(), m.parameters.end());
  const TsvTable table(dir / "descriptors.tsv", required);
  if (table.header() != required) {
    throw core::InputError(table.name() + ": header must be exactly: point index component LA0" +
                           (linear ? " and the parameters" : ""));
  }
  if (table.size() != static_cast<std::size_t>(points) * kDescriptorSize) {
    throw core::InputError(core::Format("%s: %zu rows, expected %d points × 8 components",
                                        table.name().c_str(), table.size(), points));
  }
  const Eigen::Index n = static_cast<Eigen::Index>(table.size());
  m.la0.resize(n);
  m.mla.resize(n, linear ? static_cast<Eigen::Index>(m.parameters.size()) : 0);
  for (std::size_t r = 0; r < table.size(); ++r) {
    const int c = static_cast<int>(r % kDescriptorSize);
    if (table.At(r, "component") != kDescriptorNames[c])
      table.Fail(r, "component", std::string("expected ") + kDescriptorNames[c]);
    const long long index = table.Integer(r, "index");
    if (index < 0 || index >= shape.point_count() ||
        shape.points()[index].name != table.At(r, "point")) {
      table.Fail(r, "index",
                 "expected the index of point '" + table.At(r, "point") + "' in the shape model");
    }
    if (c == 0) {
      m.points.push_back(static_cast<int>(index));
      m.point_names.push_back(table.At(r, "point"));
    } else if (m.points.back() != index) {
      table.Fail(r, "index", "the 8 components of a point must be consecutive");
    }
    m.la0(static_cast<Eigen::Index>(r)) = ParseFloat(table, r, "LA0");
    for (Eigen::Index k = 0; k < m.mla.cols(); ++k)
      m.mla(static_cast<Eigen::Index>(r), k) = ParseFloat(table, r, m.parameters[k]);
  }
  return m;
}

fs::path AppearanceModelDir(const fs::path& model_dir, const std::string& look,
                            AppearanceKind kind) {
  const fs::path dir = model_dir / "appearance" / look / AppearanceKindName(kind);
  if (!fs::is_regular_file(dir / "appearance.json")) {
    throw core::InputError(dir.string() + ": no " + AppearanceKindName(kind) +
                           " appearance model for the look '" + look +
                           "' (build it with: plavis appearance build SESSION --model " +
                           model_dir.string() + " --look " + look + ")");
  }
  return dir;
}

}  // namespace plavis::tracker
