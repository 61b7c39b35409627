// The YAML scene loader and validator. It walks the yaml-cpp tree once,
// filling the Scene structs and recording every problem it meets (unknown
// keys with a suggestion, missing keys, wrong types, non-physical values,
// unknown names, missing files, missing interaction pairs) instead of stopping
// at the first, then throws them all in one SceneError. --set overrides are
// applied to the tree first; their nodes carry no file position, which is how
// a diagnostic knows to name "--set" instead of a file line.
#include "scene_loader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <tuple>
#include <utility>

namespace grist::scene {

std::string format_diagnostic(const Diagnostic& d) {
    std::string out = d.where.file;
    if (d.where.line > 0) {
        out += ":" + std::to_string(d.where.line) + ":" + std::to_string(d.where.column) + ":";
        if (!d.where.key_path.empty()) out += " " + d.where.key_path + ":";
    } else {
        if (!d.where.key_path.empty()) out += " " + d.where.key_path;
        out += ":";
    }
    return out + " " + d.message;
}

namespace {

std::string join_diagnostics(const std::vector<Diagnostic>& all) {
    std::string out;
    for (const Diagnostic& d : all) {
        if (!out.empty()) out += '\n';
        out += format_diagnostic(d);
    }
    return out;
}

}  // namespace

SceneError::SceneError(std::vector<Diagnostic> all)
    : std::runtime_error(join_diagnostics(all)), diagnostics(std::move(all)) {}

namespace {

namespace fs = std::filesystem;
using YAML::Node;
using Keys = std::vector<std::string>;

constexpr const char* kOverrideFile = "--set";

// ---------------------------------------------------------------- text helpers

std::string num_text(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

std::string vec_text(const Vec3& v) {
    return "[" + num_text(v.x) + ", " + num_text(v.y) + ", " + num_text(v.z) + "]";
}

std::string join(const Keys& words, std::string_view sep = ", ") {
    std::string out;
    for (const std::string& w : words) {
        if (!out.empty()) out += sep;
        out += w;
    }
    return out;
}

char lower(char c) {
    return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

// Optimal-string-alignment distance (Levenshtein plus adjacent swaps), case-insensitive.
std::size_t edit_distance(std::string_view a, std::string_view b) {
    const std::size_t n = a.size(), m = b.size();
    std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
    for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
    for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
    for (std::size_t i = 1; i <= n; ++i) {
        for (std::size_t j = 1; j <= m; ++j) {
            const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
                lower(a[i - 2]) == lower(b[j - 1]))
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    }
    return d[n][m];
}

// The closest of `options` to `word`, if it is close enough to be a likely typo.
std::optional<std::string> closest(std::string_view word, const Keys& options) {
    const std::size_t limit = word.size() <= 3 ? 1 : 2;
    std::optional<std::string> best;
    std::size_t best_d = limit + 1;
    for (const std::string& o : options) {
        const std::size_t dist = edit_distance(word, o);
        if (dist < best_d) {
            best_d = dist;
            best = o;
        }
    }
    return best;
}

std::string did_you_mean(std::string_view word, const Keys& options) {
    const auto c = closest(word, options);
    return c ? "; did you mean '" + *c + "'?" : std::string();
}

bool is_quoted(const Node& n) {
    return n.Tag() == "!";
}

std::string describe(const Node& n) {
    switch (n.Type()) {
        case YAML::NodeType::Null:
            return "an empty value";
        case YAML::NodeType::Scalar:
            return (is_quoted(n) ? "the quoted string '" : "'") + n.Scalar() + "'";
        case YAML::NodeType::Sequence:
            return "a list of " + std::to_string(n.size()) + (n.size() == 1 ? " item" : " items");
        case YAML::NodeType::Map:
            return "a map";
        case YAML::NodeType::Undefined:
            break;
    }
    return "nothing";
}

// The last key of a key path, without list indices: "walls[0].radius" -> "radius".
std::string leaf(const std::string& path) {
    std::string s = path.substr(path.rfind('.') == std::string::npos ? 0 : path.rfind('.') + 1);
    const auto br = s.find('[');
    return br == std::string::npos ? s : s.substr(0, br);
}

std::string child_path(const std::string& parent, const std::string& key) {
    return parent.empty() ? key : parent + "." + key;
}

// ------------------------------------------------------------- number parsing

enum class NumberStatus { Ok, NotNumber, NonFinite, OutOfRange };

NumberStatus parse_double(std::string_view s, double& out) {
    std::string low;
    for (char c : s) low += lower(c);
    std::string_view body = low;
    if (!body.empty() && (body.front() == '+' || body.front() == '-')) body.remove_prefix(1);
    if (body == ".inf" || body == "inf" || body == "infinity" || body == ".nan" || body == "nan")
        return NumberStatus::NonFinite;
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    if (s.empty()) return NumberStatus::NotNumber;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    if (r.ec == std::errc::result_out_of_range) return NumberStatus::OutOfRange;
    if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return NumberStatus::NotNumber;
    return std::isfinite(out) ? NumberStatus::Ok : NumberStatus::NonFinite;
}

// An integer, written as digits or as an exactly integral number such as 1e4.
bool parse_integer(std::string_view s, long long& out) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
    if (r.ec == std::errc() && r.ptr == s.data() + s.size()) return true;
    double d = 0.0;
    if (parse_double(s, d) != NumberStatus::Ok) return false;
    if (std::floor(d) != d || std::fabs(d) > 9.0e15) return false;
    out = static_cast<long long>(d);
    return true;
}

// ------------------------------------------------------------- tree walking

// A value in the tree with its key path and where its key (or list item) was
// written: null values have no useful mark of their own.
struct Val {
    Node node;
    std::string path;
    YAML::Mark key_mark;
};

struct NameUse {
    std::string path;
    int line = 0;
    bool given = true;  // written in the file, as opposed to a default name
};

struct MaterialUse {
    std::string material;
    std::string who;  // "particle source 'beads'" / "wall 'drum'"
};

class Loader;

// The keys of one map in the tree: reports a non-map, duplicate keys and
// (through check_keys) unknown keys, then hands out the values.
class MapReader {
  public:
    MapReader(Loader& loader, const Val& v, const std::string& expected);
    bool ok() const { return ok_; }
    const Val& self() const { return self_; }
    std::optional<Val> get(const std::string& key) const;
    bool has(const std::string& key) const { return get(key).has_value(); }
    std::optional<Val> require(const std::string& key, const std::string& hint);
    // Reports a problem of the map as a whole (e.g. "exactly one of a or b"),
    // where require() would report its missing keys.
    void error_here(std::string message);
    // `allowed` are the keys valid here; `known` (a superset, optional) the
    // keys valid for other kinds of this item, named in a clearer message.
    void check_keys(const Keys& allowed, const std::string& kind = {}, const Keys& known = {});

  private:
    struct Entry {
        std::string key;
        Val val;
    };
    Loader& loader_;
    Val self_;
    bool ok_ = false;
    std::vector<Entry> entries_;
};

class Loader {
  public:
    Loader(std::string file, std::string directory)
        : file_(std::move(file)), directory_(std::move(directory)) {}

    std::vector<Diagnostic> diagnostics;

    SourceLocation location(const YAML::Mark& m, const std::string& path) const {
        if (m.is_null()) return {kOverrideFile, 0, 0, path};
        return {file_, m.line + 1, m.column + 1, path};
    }
    static YAML::Mark value_mark(const Val& v) {
        const YAML::Mark m = v.node.Mark();
        if (m.is_null()) return m;
        return v.node.IsNull() ? v.key_mark : m;
    }
    void error(const YAML::Mark& m, const std::string& path, std::string message) {
        diagnostics.push_back({location(m, path), std::move(message)});
    }
    void error_at(const Val& v, std::string message) {
        error(value_mark(v), v.path, std::move(message));
    }
    void error_key(const Val& v, std::string message) {
        error(v.key_mark, v.path, std::move(message));
    }

    Scene run(const Node& root, const std::string& path);

  private:
    // scalar and vector values
    std::optional<double> number(const Val& v, const std::string& expected = "a number");
    std::optional<double> positive(const Val& v, const std::string& unit);
    std::optional<double> non_negative(const Val& v, const std::string& unit);
    std::optional<double> interval(const Val& v, double lo, bool lo_closed, double hi,
                                   bool hi_closed);
    std::optional<long long> integer(const Val& v, long long min_value, const std::string& what);
    std::optional<bool> boolean(const Val& v);
    std::optional<std::string> text(const Val& v, const std::string& expected);
    std::optional<std::string> name(const Val& v);
    std::optional<std::string> choice(const Val& v, const Keys& options);
    std::optional<Vec3> vec3(const Val& v);
    std::optional<Vec3> direction(const Val& v);
    std::optional<std::vector<Val>> list(const Val& v, const std::string& of_what);
    std::optional<std::vector<std::vector<double>>> table(const Val& v, std::size_t width,
                                                          const std::string& row,
                                                          const std::string& units);
    std::optional<std::string> existing_file(const Val& v, const std::string& kind_text);
    std::optional<std::string> material_ref(const Val& v);
    void check_min_below_max(const Val& min_v, const Vec3& lo, const Vec3& hi);
    void unique_name(std::map<std::string, NameUse>& seen, const std::string& kind,
                     const std::string& item_name, const Val& at, bool given,
                     const std::string& item_path);

    // sections
    void read_time(const Val& v, Scene& s);
    void read_neighbor(const Val& v, Scene& s);
    void read_materials(const Val& v, Scene& s);
    void read_interactions(const Val& v, Scene& s);
    void read_bond(const Val& v, const Scene& s, InteractionDefScene& d);
    void read_wall(const Val& item, std::size_t k, Scene& s);
    void read_mesh(MapReader& m, WallDef& d);
    void read_wear(const Val& v, WallDef& d);
    void read_motion(const Val& v, MotionDef& m);
    void read_rotation(const Val& v, MotionDef& m);
    void read_oscillation(const Val& v, OscillationDef& o, bool angular);
    void read_body(const Val& v, WallDef& w, const std::optional<Val>& motion,
                   const std::optional<std::string>& type);
    void read_joint(const Val& v, JointDef& j);
    void read_particles(const Val& item, std::size_t k, Scene& s);
    void read_region(const Val& v, RegionDef& r);
    void read_distribution(const Val& v, SizeDistributionDef& d);
    void read_output(const Val& v, OutputDef& o);
    void read_heat(const Val& v, Scene& s);
    void check_heat(const Scene& s);
    // A `temperature` key of a wall or particle source: K > 0, only with `heat`.
    std::optional<double> temperature(const Val& v, const char* owner);
    void check_pairs(const std::optional<Val>& interactions, const Val& root);

    std::string file_;
    std::string directory_;
    std::set<std::string> declared_materials_;
    std::vector<std::string> material_order_;
    std::map<std::pair<std::string, std::string>, bool> defined_pairs_;
    std::vector<MaterialUse> particle_uses_, wall_uses_;
    std::map<std::string, NameUse> wall_names_, source_names_;
    bool heat_on_ = false;
    std::vector<MaterialUse> heated_wall_uses_;  // walls with a fixed temperature
};

MapReader::MapReader(Loader& loader, const Val& v, const std::string& expected)
    : loader_(loader), self_(v) {
    if (!v.node.IsMap()) {
        loader_.error_at(v, "expected " + expected + ", got " + describe(v.node));
        return;
    }
    ok_ = true;
    std::map<std::string, YAML::Mark> first;
    for (auto it = v.node.begin(); it != v.node.end(); ++it) {
        const Node key = it->first;
        if (!key.IsScalar()) {
            loader_.error(key.Mark(), v.path, "keys must be plain names, got " + describe(key));
            continue;
        }
        Val child{it->second, child_path(v.path, key.Scalar()), key.Mark()};
        if (const auto seen = first.find(key.Scalar()); seen != first.end()) {
            const YAML::Mark& m = seen->second;
            loader_.error_key(child, "duplicate key '" + key.Scalar() + "'" +
                                         (m.is_null() ? std::string()
                                                      : " (first given at line " +
                                                            std::to_string(m.line + 1) + ")"));
            continue;
        }
        first.emplace(key.Scalar(), key.Mark());
        entries_.push_back({key.Scalar(), std::move(child)});
    }
}

std::optional<Val> MapReader::get(const std::string& key) const {
    for (const Entry& e : entries_)
        if (e.key == key) return e.val;
    return std::nullopt;
}

std::optional<Val> MapReader::require(const std::string& key, const std::string& hint) {
    auto v = get(key);
    // A map that came from --set reports its missing keys there, not at the file key it replaced.
    const YAML::Mark at = self_.node.Mark().is_null() ? YAML::Mark::null_mark() : self_.key_mark;
    if (!v && ok_)
        loader_.error(
            at, child_path(self_.path, key),
            "missing required key '" + key + "'" + (hint.empty() ? "" : " (" + hint + ")"));
    return v;
}

void MapReader::error_here(std::string message) {
    const YAML::Mark at = self_.node.Mark().is_null() ? YAML::Mark::null_mark() : self_.key_mark;
    loader_.error(at, self_.path, std::move(message));
}

void MapReader::check_keys(const Keys& allowed, const std::string& kind, const Keys& known) {
    for (const Entry& e : entries_) {
        if (std::find(allowed.begin(), allowed.end(), e.key) != allowed.end()) continue;
        if (std::find(known.begin(), known.end(), e.key) != known.end()) {
            loader_.error_key(e.val, "key '" + e.key + "' does not apply to " + kind +
                                         " (its keys: " + join(allowed) + ")");
            continue;
        }
        const auto c = closest(e.key, allowed);
        loader_.error_key(
            e.val, "unknown key '" + e.key + "'" +
                       (c ? "; did you mean '" + *c + "'?" : "; allowed here: " + join(allowed)));
    }
}

// ---------------------------------------------------------------- values

std::optional<double> Loader::number(const Val& v, const std::string& expected) {
    if (!v.node.IsScalar()) {
        error_at(v, "expected " + expected + ", got " + describe(v.node));
        return std::nullopt;
    }
    if (is_quoted(v.node)) {
        error_at(v, "expected " + expected + ", got " + describe(v.node) +
                        " (write numbers without quotes)");
        return std::nullopt;
    }
    double out = 0.0;
    switch (parse_double(v.node.Scalar(), out)) {
        case NumberStatus::Ok:
            return out;
        case NumberStatus::NonFinite:
            error_at(v, leaf(v.path) + " " + v.node.Scalar() + " is not a finite number");
            return std::nullopt;
        case NumberStatus::OutOfRange:
            error_at(v, leaf(v.path) + " " + v.node.Scalar() + " is out of the range of a double");
            return std::nullopt;
        case NumberStatus::NotNumber:
            break;
    }
    error_at(v, "expected " + expected + ", got " + describe(v.node));
    return std::nullopt;
}

std::optional<double> Loader::positive(const Val& v, const std::string& unit) {
    const auto x = number(v, "a number > 0" + (unit.empty() ? "" : " (" + unit + ")"));
    if (x && !(*x > 0.0)) {
        error_at(v, leaf(v.path) + " " + v.node.Scalar() + " must be > 0" +
                        (unit.empty() ? "" : " (" + unit + ")"));
        return std::nullopt;
    }
    return x;
}

std::optional<double> Loader::non_negative(const Val& v, const std::string& unit) {
    const auto x = number(v, "a number >= 0" + (unit.empty() ? "" : " (" + unit + ")"));
    if (x && !(*x >= 0.0)) {
        error_at(v, leaf(v.path) + " " + v.node.Scalar() + " must be >= 0" +
                        (unit.empty() ? "" : " (" + unit + ")"));
        return std::nullopt;
    }
    return x;
}

std::optional<double> Loader::interval(const Val& v, double lo, bool lo_closed, double hi,
                                       bool hi_closed) {
    const std::string range = std::string(lo_closed ? "[" : "(") + num_text(lo) + ", " +
                              num_text(hi) + (hi_closed ? "]" : ")");
    const auto x = number(v, "a number in " + range);
    if (!x) return x;
    const bool above = lo_closed ? *x >= lo : *x > lo;
    const bool below = hi_closed ? *x <= hi : *x < hi;
    if (!above || !below) {
        error_at(v, leaf(v.path) + " " + v.node.Scalar() + " is outside " + range);
        return std::nullopt;
    }
    return x;
}

std::optional<long long> Loader::integer(const Val& v, long long min_value,
                                         const std::string& what) {
    long long out = 0;
    if (!v.node.IsScalar() || is_quoted(v.node) || !parse_integer(v.node.Scalar(), out)) {
        error_at(v, "expected " + what + ", got " + describe(v.node));
        return std::nullopt;
    }
    if (out < min_value) {
        error_at(v, leaf(v.path) + " " + v.node.Scalar() + " must be " + what);
        return std::nullopt;
    }
    return out;
}

std::optional<bool> Loader::boolean(const Val& v) {
    bool out = false;
    if (!v.node.IsScalar() || is_quoted(v.node) || !YAML::convert<bool>::decode(v.node, out)) {
        error_at(v, "expected true or false, got " + describe(v.node));
        return std::nullopt;
    }
    return out;
}

std::optional<std::string> Loader::text(const Val& v, const std::string& expected) {
    if (!v.node.IsScalar()) {
        error_at(v, "expected " + expected + ", got " + describe(v.node));
        return std::nullopt;
    }
    return v.node.Scalar();
}

std::optional<std::string> Loader::name(const Val& v) {
    auto s = text(v, "a name");
    if (s && s->empty()) {
        error_at(v, "a name must not be empty");
        return std::nullopt;
    }
    return s;
}

std::optional<std::string> Loader::choice(const Val& v, const Keys& options) {
    auto s = text(v, "one of " + join(options));
    if (!s) return s;
    if (std::find(options.begin(), options.end(), *s) == options.end()) {
        error_at(v, leaf(v.path) + " '" + *s + "' is not one of " + join(options) +
                        did_you_mean(*s, options));
        return std::nullopt;
    }
    return s;
}

std::optional<Vec3> Loader::vec3(const Val& v) {
    if (!v.node.IsSequence() || v.node.size() != 3) {
        error_at(v, "expected a list of 3 numbers [x, y, z], got " + describe(v.node));
        return std::nullopt;
    }
    Vec3 out;
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
        const Node e = v.node[static_cast<std::size_t>(k)];
        const Val ev{e, v.path + "[" + std::to_string(k) + "]", value_mark(v)};
        if (const auto x = number(ev))
            out[k] = *x;
        else
            ok = false;
    }
    if (!ok) return std::nullopt;
    return out;
}

std::optional<Vec3> Loader::direction(const Val& v) {
    const auto d = vec3(v);
    if (!d) return d;
    const Vec3 u = unit_or_zero(*d);
    if (!(norm(*d) > 0.0) || !all_finite(u) || !(norm(u) > 0.5)) {
        error_at(v, leaf(v.path) + " " + vec_text(*d) +
                        " must be a non-zero vector (it is normalised to unit length)");
        return std::nullopt;
    }
    return u;
}

std::optional<std::vector<Val>> Loader::list(const Val& v, const std::string& of_what) {
    if (!v.node.IsSequence()) {
        error_at(v, "expected a list of " + of_what + ", got " + describe(v.node));
        return std::nullopt;
    }
    std::vector<Val> out;
    for (std::size_t i = 0; i < v.node.size(); ++i) {
        const Node item = v.node[i];
        const YAML::Mark m =
            (item.IsNull() && !item.Mark().is_null()) ? value_mark(v) : item.Mark();
        out.push_back({item, v.path + "[" + std::to_string(i) + "]", m});
    }
    return out;
}

// A table of rows [t, ...] of `width` numbers each, at least 2 rows, the
// first column (a time) strictly increasing. `row` names a row ("[t, omega]"),
// `units` its units ("s, rad/s").
std::optional<std::vector<std::vector<double>>> Loader::table(const Val& v, std::size_t width,
                                                              const std::string& row,
                                                              const std::string& units) {
    const std::string row_text = row + " (" + units + ")";
    const auto rows = list(v, "rows " + row_text);
    if (!rows) return std::nullopt;
    bool ok = true;
    if (rows->size() < 2) {
        error_at(v, leaf(v.path) + " needs at least 2 rows " + row_text + ", got " +
                        std::to_string(rows->size()));
        ok = false;
    }
    std::vector<std::vector<double>> out;
    std::optional<double> previous;  // time of the last well-formed row
    for (const Val& r : *rows) {
        if (!r.node.IsSequence() || r.node.size() != width) {
            error_at(r, "expected a row " + row + " of " + std::to_string(width) +
                            " numbers, got " + describe(r.node));
            ok = false;
            continue;
        }
        std::vector<double> values(width, 0.0);
        bool row_ok = true;
        for (std::size_t k = 0; k < width; ++k) {
            const Val e{r.node[k], r.path + "[" + std::to_string(k) + "]", value_mark(r)};
            if (const auto x = number(e, k == 0 ? "a time (s)" : "a number"))
                values[k] = *x;
            else
                row_ok = false;
        }
        if (!row_ok) {
            ok = false;
            continue;
        }
        if (previous && !(values[0] > *previous)) {
            const Val t{r.node[0], r.path + "[0]", value_mark(r)};
            error_at(t, "time " + num_text(values[0]) + " must be > the previous row's time " +
                            num_text(*previous) + " (times strictly increasing)");
            ok = false;
        }
        previous = values[0];
        out.push_back(std::move(values));
    }
    if (!ok) return std::nullopt;
    return out;
}

// A file named relative to the scene's folder (unless absolute): the resolved
// path, with a diagnostic when it is empty, missing, a directory or unreadable.
// `kind_text` names what it should be ("a CSV file").
std::optional<std::string> Loader::existing_file(const Val& v, const std::string& kind_text) {
    const auto x = text(v, kind_text + " path");
    if (!x) return std::nullopt;
    if (x->empty()) {
        error_at(v, "file must name " + kind_text);
        return std::nullopt;
    }
    const fs::path p(*x);
    const fs::path resolved = p.is_absolute() ? p : (fs::path(directory_) / p).lexically_normal();
    const std::string out = resolved.string();
    std::error_code ec;
    if (!fs::exists(resolved, ec)) {
        error_at(v, "file '" + *x + "' does not exist (looked for '" + out + "')");
    } else if (fs::is_directory(resolved, ec)) {
        error_at(v, "file '" + *x + "' is a directory, not " + kind_text);
    } else if (std::ifstream in(resolved); !in) {
        error_at(v, "file '" + *x + "' cannot be read");
    }
    return out;
}

std::optional<std::string> Loader::material_ref(const Val& v) {
    auto s = name(v);
    if (!s) return s;
    if (declared_materials_.count(*s) == 0) {
        error_at(v, "material '" + *s + "' is not defined under 'materials'" +
                        (material_order_.empty() ? std::string()
                                                 : " (defined: " + join(material_order_) + ")") +
                        did_you_mean(*s, material_order_));
        return std::nullopt;
    }
    return s;
}

void Loader::check_min_below_max(const Val& min_v, const Vec3& lo, const Vec3& hi) {
    const char* axes = "xyz";
    std::string bad;
    for (int k = 0; k < 3; ++k) {
        if (!(lo[k] < hi[k])) {
            if (!bad.empty()) bad += ", ";
            bad += std::string(1, axes[k]) + ": " + num_text(lo[k]) + " >= " + num_text(hi[k]);
        }
    }
    if (!bad.empty())
        error_at(min_v, "min " + vec_text(lo) + " must be < max " + vec_text(hi) +
                            " in every component (" + bad + ")");
}

void Loader::unique_name(std::map<std::string, NameUse>& seen, const std::string& kind,
                         const std::string& item_name, const Val& at, bool given,
                         const std::string& item_path) {
    const YAML::Mark m = given ? value_mark(at) : at.key_mark;
    const int line = m.is_null() ? 0 : m.line + 1;
    const auto [it, inserted] = seen.emplace(item_name, NameUse{item_path, line, given});
    if (inserted) return;
    const NameUse& first = it->second;
    const std::string first_text =
        first.path + (first.line > 0 ? " (line " + std::to_string(first.line) + ")" : "") +
        (first.given ? "" : " as its default name");
    if (given)
        error_at(at,
                 "duplicate " + kind + " name '" + item_name + "'; already used by " + first_text);
    else
        error_key(at, item_path + " has no name and its default name '" + item_name +
                          "' is already used by " + first_text + "; give it a name");
}

// ---------------------------------------------------------------- sections

void Loader::read_time(const Val& v, Scene& s) {
    MapReader m(*this, v, "a map with duration, dt, characteristic_velocity");
    if (!m.ok()) return;
    m.check_keys({"duration", "dt", "characteristic_velocity"});
    if (auto d = m.require("duration", "simulated time in s, > 0"))
        if (auto x = positive(*d, "s")) s.duration = *x;
    if (auto d = m.get("dt")) {
        if (d->node.IsScalar() && !is_quoted(d->node) && d->node.Scalar() == "auto") {
            s.dt.reset();
        } else {
            const auto x = number(*d, "'auto' or a number > 0 (s)");
            if (x && !(*x > 0.0))
                error_at(*d, "dt " + d->node.Scalar() + " must be > 0 (s), or 'auto'");
            else if (x) {
                s.dt = *x;
                s.dt_where = location(value_mark(*d), d->path);
            }
        }
    }
    if (auto d = m.get("characteristic_velocity"))
        if (auto x = positive(*d, "m/s")) s.characteristic_velocity = *x;
}

void Loader::read_neighbor(const Val& v, Scene& s) {
    MapReader m(*this, v, "a map with skin, sort_every");
    if (!m.ok()) return;
    m.check_keys({"skin", "sort_every"});
    if (auto d = m.get("skin"))
        if (auto x = positive(*d, "m")) s.skin = *x;
    if (auto d = m.get("sort_every")) {
        if (auto x = integer(*d, 0, "an integer >= 0")) {
            if (*x > INT_MAX)
                error_at(*d, "sort_every " + d->node.Scalar() + " is too large");
            else
                s.sort_every = static_cast<int>(*x);
        }
    }
}

void Loader::read_materials(const Val& v, Scene& s) {
    const auto items =
        list(v, "materials (maps with name, density, youngs_modulus, poisson_ratio)");
    if (!items) return;
    if (items->empty()) error_at(v, "materials must list at least one material");
    std::map<std::string, NameUse> names;
    // Read before the sections that refer to materials, so their names can be checked.
    for (const Val& item : *items) {
        MapReader m(*this, item,
                    "a material (a map with name, density, youngs_modulus, poisson_ratio)");
        if (!m.ok()) continue;
        m.check_keys({"name", "density", "youngs_modulus", "poisson_ratio", "thermal_conductivity",
                      "specific_heat"});
        MaterialDef d;
        d.where = location(item.key_mark, item.path);
        if (auto n = m.require("name", "used by interactions, walls and particles")) {
            if (auto x = name(*n)) {
                d.name = *x;
                if (declared_materials_.insert(*x).second) material_order_.push_back(*x);
                unique_name(names, "material", *x, *n, true, item.path);
            }
        }
        if (auto n = m.require("density", "kg/m^3, > 0"))
            if (auto x = positive(*n, "kg/m^3")) d.density = *x;
        if (auto n = m.require("youngs_modulus", "Pa, > 0"))
            if (auto x = positive(*n, "Pa")) d.youngs_modulus = *x;
        if (auto n = m.require("poisson_ratio", "in [0, 0.5)"))
            if (auto x = interval(*n, 0.0, true, 0.5, false)) d.poisson_ratio = *x;
        if (auto n = m.get("thermal_conductivity"))
            if (auto x = positive(*n, "W/(m K)")) d.thermal_conductivity = *x;
        if (auto n = m.get("specific_heat"))
            if (auto x = positive(*n, "J/(kg K)")) d.specific_heat = *x;
        s.materials.push_back(std::move(d));
    }
}

void Loader::read_interactions(const Val& v, Scene& s) {
    const auto items = list(v, "interactions (maps with materials: [a, b], law, ...)");
    if (!items) return;
    std::map<std::pair<std::string, std::string>, int> first_line;
    for (const Val& item : *items) {
        MapReader m(*this, item, "an interaction (a map with materials: [a, b], law, ...)");
        if (!m.ok()) continue;
        m.check_keys({"materials",
                      "law",
                      "restitution",
                      "friction",
                      "rolling_friction",
                      "rolling_model",
                      "rolling_damping",
                      "characteristic_velocity",
                      "yield_strength",
                      "damping_factor",
                      "tangential_stiffness_factor",
                      "unloading_floor",
                      "reload_stiffness",
                      "tangential_stiffness_ratio",
                      "cohesion_energy_density",
                      "tangential_model",
                      "dynamic_friction",
                      "adhesion",
                      "adhesion_distance",
                      "adhesion_force_fraction",
                      "adhesion_stiffness_ratio",
                      "surface_energy",
                      "bond"});
        InteractionDefScene d;
        d.where = location(item.key_mark, item.path);
        if (auto mv = m.require("materials", "the two material names, e.g. [glass, steel]")) {
            if (!mv->node.IsSequence() || mv->node.size() != 2) {
                error_at(*mv,
                         "expected a list of 2 material names [a, b], got " + describe(mv->node));
            } else if (const auto two = list(*mv, "material names")) {
                const auto a = material_ref((*two)[0]);
                const auto b = material_ref((*two)[1]);
                if (a) d.material_a = *a;
                if (b) d.material_b = *b;
                if (a && b) {
                    const auto key = std::minmax(*a, *b);
                    const std::pair<std::string, std::string> pair{key.first, key.second};
                    const YAML::Mark mk = value_mark(*mv);
                    const int line = mk.is_null() ? 0 : mk.line + 1;
                    if (const auto f = first_line.find(pair); f != first_line.end()) {
                        error_at(*mv, "duplicate interaction for the material pair [" + pair.first +
                                          ", " + pair.second + "]" +
                                          (f->second > 0 ? "; first defined at line " +
                                                               std::to_string(f->second)
                                                         : std::string("; already defined")));
                    } else {
                        first_line.emplace(pair, line);
                        defined_pairs_[pair] = true;
                    }
                }
            }
        }
        std::optional<std::string> law;
        if (auto n = m.get("law")) {
            law = choice(*n, {"hertz_mindlin", "linear_spring", "hysteretic_spring",
                              "rocky_linear_hysteresis", "jkr"});
            if (law)
                d.law = *law == "linear_spring"             ? LawKind::LinearSpring
                        : *law == "hysteretic_spring"       ? LawKind::HystereticSpring
                        : *law == "rocky_linear_hysteresis" ? LawKind::RockyLinearHysteresis
                        : *law == "jkr"                     ? LawKind::Jkr
                                                            : LawKind::HertzMindlin;
        }
        // A key that belongs to other laws: an invalid law has its own
        // diagnostic, so only a known other law (or the default) is a conflict.
        const bool law_given = m.has("law");
        const std::string law_text = law ? *law : std::string("hertz_mindlin, the default");
        auto only_for = [&](const Val& n, const std::string& key,
                            std::initializer_list<const char*> laws) {
            if (law_given && !law) return;
            const std::string current = law ? *law : std::string("hertz_mindlin");
            std::string names;
            for (const char* l : laws) {
                if (current == l) return;
                names += names.empty() ? std::string(l) : std::string(" or ") + l;
            }
            error_key(n, key + " only applies to law " + names + " (this interaction uses " +
                             law_text + ")");
        };
        if (auto n = m.get("restitution"))
            if (auto x = interval(*n, 0.0, false, 1.0, true)) d.restitution = *x;
        if (auto n = m.get("friction"))
            if (auto x = non_negative(*n, "")) d.friction = *x;
        if (auto n = m.get("rolling_friction"))
            if (auto x = non_negative(*n, "")) d.rolling_friction = *x;
        std::optional<std::string> rolling;
        if (auto n = m.get("rolling_model")) {
            // The scene values are the engine's rolling model names (kRollingModels).
            Keys models;
            for (const RollingModel& r : kRollingModels)
                if (r.law != RollingLaw::None) models.push_back(r.name + 1);  // without the '+'
            rolling = choice(*n, models);
            if (rolling)
                for (const RollingModel& r : kRollingModels)
                    if (r.law != RollingLaw::None && *rolling == r.name + 1)
                        d.rolling_model = r.law;
            if (!m.has("rolling_friction"))
                error_key(*n,
                          "rolling_model needs rolling_friction > 0 (without it no rolling model "
                          "is used)");
        }
        if (auto n = m.get("rolling_damping")) {
            if (auto x = non_negative(*n, "")) d.rolling_damping = *x;
            if (!rolling || *rolling != "epsd")
                error_key(*n, "rolling_damping only applies to rolling_model epsd");
        }
        if (auto n = m.get("characteristic_velocity")) {
            if (auto x = positive(*n, "m/s")) d.characteristic_velocity = *x;
            only_for(*n, "characteristic_velocity", {"linear_spring"});
        }
        if (auto n = m.get("yield_strength")) {
            if (auto x = positive(*n, "Pa")) d.yield_strength = *x;
            only_for(*n, "yield_strength", {"hysteretic_spring"});
        }
        if (auto n = m.get("damping_factor")) {
            if (auto x = interval(*n, 0.0, true, 1.0, true)) d.damping_factor = *x;
            only_for(*n, "damping_factor", {"hysteretic_spring"});
        }
        if (auto n = m.get("tangential_stiffness_factor")) {
            if (auto x = positive(*n, "")) d.tangential_stiffness_factor = *x;
            only_for(*n, "tangential_stiffness_factor", {"hysteretic_spring"});
        }
        if (auto n = m.get("unloading_floor")) {
            if (auto x = interval(*n, 0.0, true, 1.0, false)) d.unloading_floor = *x;
            only_for(*n, "unloading_floor", {"rocky_linear_hysteresis"});
        }
        if (auto n = m.get("reload_stiffness")) {
            if (auto c = choice(*n, {"unloading", "loading"}))
                d.reload_with_loading_stiffness = *c == "loading";
            only_for(*n, "reload_stiffness", {"rocky_linear_hysteresis"});
        }
        if (auto n = m.get("tangential_stiffness_ratio")) {
            if (auto x = positive(*n, "")) d.tangential_stiffness_ratio = *x;
            only_for(*n, "tangential_stiffness_ratio", {"rocky_linear_hysteresis"});
        }
        if (auto n = m.get("cohesion_energy_density")) {
            if (auto x = non_negative(*n, "J/m^3")) d.cohesion_energy_density = *x;
            only_for(*n, "cohesion_energy_density", {"hertz_mindlin"});
        }
        // Rocky elastic-frictional tangential law (force-laws.md 6.14).
        if (auto n = m.get("tangential_model")) {
            if (auto c = choice(*n, {"mindlin", "rocky"})) d.rocky_tangential = *c == "rocky";
            if (d.rocky_tangential)
                only_for(*n, "tangential_model rocky", {"rocky_linear_hysteresis"});
        }
        if (auto n = m.get("dynamic_friction")) {
            if (auto x = non_negative(*n, "")) {
                d.dynamic_friction = *x;
                if (*x > d.friction)
                    error_key(*n, "dynamic_friction " + n->node.Scalar() +
                                      " must not exceed friction (mu_s = " + num_text(d.friction) +
                                      ")");
            }
            if (!d.rocky_tangential)
                error_key(*n, "dynamic_friction only applies to tangential_model rocky");
        }
        // Rocky adhesion (6.13).
        if (auto n = m.get("adhesion")) {
            if (auto c = choice(*n, {"none", "constant", "linear"}))
                d.adhesion = *c == "constant" ? AdhesionKind::Constant
                             : *c == "linear" ? AdhesionKind::Linear
                                              : AdhesionKind::None;
            if (d.adhesion != AdhesionKind::None) {
                only_for(*n, "adhesion", {"rocky_linear_hysteresis"});
                if (!m.has("adhesion_distance"))
                    error_key(
                        *n,
                        "adhesion needs adhesion_distance (m, > 0: the gap below which it acts)");
                if (d.adhesion == AdhesionKind::Constant && !m.has("adhesion_force_fraction"))
                    error_key(*n,
                              "adhesion constant needs adhesion_force_fraction (f_a, 1 = the "
                              "particle's weight)");
                if (d.adhesion == AdhesionKind::Linear && !m.has("adhesion_stiffness_ratio"))
                    error_key(*n, "adhesion linear needs adhesion_stiffness_ratio (k_a in [0, 1])");
            }
        }
        auto adhesion_key = [&](const Val& n, const std::string& key, AdhesionKind kind) {
            // kind None: any adhesion model.
            if (kind == AdhesionKind::None ? d.adhesion != AdhesionKind::None : d.adhesion == kind)
                return;
            error_key(n, key + " only applies to adhesion " +
                             (kind == AdhesionKind::Constant ? "constant"
                              : kind == AdhesionKind::Linear ? "linear"
                                                             : "constant or linear"));
        };
        if (auto n = m.get("adhesion_distance")) {
            if (auto x = positive(*n, "m")) d.adhesion_distance = *x;
            adhesion_key(*n, "adhesion_distance", AdhesionKind::None);
        }
        if (auto n = m.get("adhesion_force_fraction")) {
            if (auto x = non_negative(*n, "")) d.adhesion_force_fraction = *x;
            adhesion_key(*n, "adhesion_force_fraction", AdhesionKind::Constant);
        }
        if (auto n = m.get("adhesion_stiffness_ratio")) {
            if (auto x = interval(*n, 0.0, true, 1.0, true)) d.adhesion_stiffness_ratio = *x;
            adhesion_key(*n, "adhesion_stiffness_ratio", AdhesionKind::Linear);
        }
        // JKR (6.7).
        if (auto n = m.get("surface_energy")) {
            if (auto x = non_negative(*n, "J/m^2")) d.surface_energy = *x;
            only_for(*n, "surface_energy", {"jkr"});
        } else if (law && *law == "jkr") {
            error_key(*m.get("law"),
                      "law jkr needs surface_energy (J/m^2, >= 0; 0 is Hertz-Mindlin)");
        }
        if (auto n = m.get("bond")) read_bond(*n, s, d);
        s.interactions.push_back(std::move(d));
    }
}

// interactions[].bond (force-laws.md 6.5): the four stiffness and strength
// values are required, the ratios and the formation time have defaults.
void Loader::read_bond(const Val& v, const Scene& s, InteractionDefScene& d) {
    const std::string expected =
        "a bond map with normal_stiffness, shear_stiffness, normal_strength, shear_strength and "
        "optionally radius_ratio, contact_radius_ratio, formation_time";
    MapReader m(*this, v, expected);
    if (!m.ok()) return;
    m.check_keys({"radius_ratio", "contact_radius_ratio", "normal_stiffness", "shear_stiffness",
                  "normal_strength", "shear_strength", "formation_time"});
    BondDefScene b;
    if (auto n = m.get("radius_ratio"))
        if (auto x = interval(*n, 0.0, false, 1.0, true)) b.radius_ratio = *x;
    if (auto n = m.get("contact_radius_ratio")) {
        if (auto x = number(*n, "a number >= 1")) {
            if (*x >= 1.0)
                b.contact_radius_ratio = *x;
            else
                error_at(*n, "contact_radius_ratio " + n->node.Scalar() +
                                 " must be >= 1 (it multiplies the particle radii; 1 bonds "
                                 "touching particles only)");
        }
    }
    if (auto n = m.require("normal_stiffness", "S_n, N/m^3 > 0"))
        if (auto x = positive(*n, "N/m^3")) b.normal_stiffness = *x;
    if (auto n = m.require("shear_stiffness", "S_t, N/m^3 > 0"))
        if (auto x = positive(*n, "N/m^3")) b.shear_stiffness = *x;
    if (auto n = m.require("normal_strength", "sigma_max, Pa > 0"))
        if (auto x = positive(*n, "Pa")) b.normal_strength = *x;
    if (auto n = m.require("shear_strength", "tau_max, Pa > 0"))
        if (auto x = positive(*n, "Pa")) b.shear_strength = *x;
    if (auto n = m.get("formation_time")) {
        if (auto x = non_negative(*n, "s")) {
            b.formation_time = *x;
            if (s.duration > 0.0 && *x >= s.duration)
                error_at(*n, "formation_time " + n->node.Scalar() +
                                 " s is not before the end of the run (time.duration = " +
                                 num_text(s.duration) + " s): no bond would ever form");
        }
    }
    d.bond = b;
}

void Loader::read_rotation(const Val& v, MotionDef& md) {
    MapReader r(*this, v, "a map with axis, point, speed or speed_table");
    if (!r.ok()) return;
    r.check_keys({"axis", "point", "speed", "speed_table"});
    if (auto a = r.require("axis", "rotation axis, a non-zero 3-vector"))
        if (auto x = direction(*a)) md.rotation_axis = *x;
    if (auto a = r.get("point"))
        if (auto x = vec3(*a)) md.rotation_point = *x;
    const auto speed = r.get("speed"), speed_table = r.get("speed_table");
    if (speed && speed_table) {
        error_key(*speed_table, "give either speed or speed_table, not both");
        return;
    }
    if (!speed && !speed_table) {
        r.error_here(
            "missing 'speed' or 'speed_table' (exactly one is required: a constant speed in "
            "rad/s, or rows [t, omega] in s, rad/s)");
        return;
    }
    if (speed) {
        if (auto x = number(*speed, "a number (rad/s)")) md.rotation_speed = *x;
    } else if (auto rows = table(*speed_table, 2, "[t, omega]", "s, rad/s")) {
        for (const auto& row : *rows) {
            md.speed_table_times.push_back(row[0]);
            md.speed_table_speeds.push_back(row[1]);
        }
    }
}

void Loader::read_oscillation(const Val& v, OscillationDef& o, bool angular) {
    MapReader m(*this, v,
                angular ? "a map with axis, point, amplitude, frequency, phase"
                        : "a map with direction, amplitude, frequency, phase");
    if (!m.ok()) return;
    if (angular) {
        m.check_keys({"axis", "point", "amplitude", "frequency", "phase"});
        if (auto n = m.require("axis", "a non-zero 3-vector"))
            if (auto x = direction(*n)) o.axis = *x;
        if (auto n = m.get("point"))
            if (auto x = vec3(*n)) o.point = *x;
    } else {
        m.check_keys({"direction", "amplitude", "frequency", "phase"});
        if (auto n = m.require("direction", "a non-zero 3-vector"))
            if (auto x = direction(*n)) o.direction = *x;
    }
    const std::string amplitude_unit = angular ? "rad" : "m";
    if (auto n = m.require("amplitude", amplitude_unit + ", >= 0"))
        if (auto x = non_negative(*n, amplitude_unit)) o.amplitude = *x;
    if (auto n = m.require("frequency", "Hz, > 0"))
        if (auto x = positive(*n, "Hz")) o.frequency = *x;
    if (auto n = m.get("phase"))
        if (auto x = number(*n, "a number (rad)")) o.phase = *x;
}

void Loader::read_motion(const Val& v, MotionDef& md) {
    MapReader m(*this, v,
                "a map with velocity, rotation, oscillation, angular_oscillation, path, start, "
                "stop");
    if (!m.ok()) return;
    m.check_keys({"velocity", "rotation", "oscillation", "angular_oscillation", "path", "start",
                  "stop", "reverse_at_force"});
    if (auto n = m.get("velocity"))
        if (auto x = vec3(*n)) md.velocity = *x;
    if (auto n = m.get("rotation")) read_rotation(*n, md);
    if (auto n = m.get("oscillation")) read_oscillation(*n, md.oscillation.emplace(), false);
    if (auto n = m.get("angular_oscillation"))
        read_oscillation(*n, md.angular_oscillation.emplace(), true);
    if (auto n = m.get("path")) {
        if (auto rows = table(*n, 4, "[t, dx, dy, dz]", "s, m")) {
            for (const auto& row : *rows) {
                md.path_times.push_back(row[0]);
                md.path_displacements.push_back({row[1], row[2], row[3]});
            }
        }
    }
    std::optional<double> start = 0.0;
    if (auto n = m.get("start")) {
        start = non_negative(*n, "s");
        if (start) md.start = *start;
    }
    if (auto n = m.get("stop")) {
        const auto x = number(*n, "a number (s)");
        if (x && start && !(*x > *start))
            error_at(*n,
                     "stop " + n->node.Scalar() + " must be > start " + num_text(*start) + " (s)");
        else if (x)
            md.stop = *x;
    }
    if (auto n = m.get("reverse_at_force")) {
        if (auto x = positive(*n, "N")) md.reverse_at_force = *x;
        const bool only_velocity = !m.has("rotation") && !m.has("oscillation") &&
                                   !m.has("angular_oscillation") && !m.has("path") &&
                                   !m.has("stop");
        if (!only_velocity || !(norm2(md.velocity) > 0.0))
            error_at(*n,
                     "reverse_at_force needs a motion that is a constant, non-zero velocity only, "
                     "with an "
                     "optional start (a press driven at constant speed until the particles push "
                     "back with "
                     "this force)");
    }
}

void Loader::read_mesh(MapReader& m, WallDef& d) {
    if (auto n = m.require("file", "an STL, OBJ or PLY file, relative to the scene's folder")) {
        // The format is checked first: a CAD model needs exporting whether it is there or not.
        std::string ext;
        if (n->node.IsScalar())
            for (char c : fs::path(n->node.Scalar()).extension().string()) ext += lower(c);
        const std::string given = n->node.IsScalar() ? n->node.Scalar() : std::string();
        if (n->node.IsScalar() && !given.empty() &&
            (ext == ".step" || ext == ".stp" || ext == ".igs" || ext == ".iges")) {
            error_at(*n, "file '" + given +
                             "' is a CAD model (STEP/IGES), which grist does not read; export "
                             "the part from the CAD tool as a triangle mesh (STL, OBJ or PLY) "
                             "and name that file here");
        } else if (n->node.IsScalar() && !given.empty() && ext != ".stl" && ext != ".obj" &&
                   ext != ".ply") {
            error_at(*n, "file '" + given + "' " +
                             (ext.empty() ? std::string("has no extension")
                                          : "has the extension '" + ext + "'") +
                             "; a mesh wall reads .stl, .obj or .ply files");
        } else if (auto x = existing_file(*n, "an STL, OBJ or PLY mesh file")) {
            d.file = *x;
        }
    }
    if (auto n = m.get("scale"))
        if (auto x = positive(*n, "file unit to m, e.g. 0.001 for a file in mm"))
            d.placement.scale = *x;
    if (auto n = m.get("rotate")) {
        MapReader r(*this, *n, "a map with axis and angle (rad)");
        if (r.ok()) {
            r.check_keys({"axis", "angle"});
            if (auto a = r.require("axis", "a non-zero 3-vector"))
                if (auto x = direction(*a)) d.placement.rotate_axis = *x;
            if (auto a = r.require("angle", "rad, right-hand rule about the axis"))
                if (auto x = number(*a, "a number (rad)")) d.placement.rotate_angle = *x;
        }
    }
    if (auto n = m.get("translate"))
        if (auto x = vec3(*n)) d.placement.translate = *x;
}

void Loader::read_wear(const Val& v, WallDef& d) {
    MapReader m(*this, v, "a wear map (archard_constant, normal_energy, deform, ...)");
    if (!m.ok()) return;
    m.check_keys({"archard_constant", "normal_energy", "deform", "deform_scale", "deform_interval",
                  "rank_by", "region_fraction", "regions"});
    WearDef w;
    w.where = location(v.key_mark, v.path);
    bool ok = true;
    if (auto n = m.get("archard_constant")) {
        if (auto x = non_negative(
                *n, "1/Pa, W = K / H (wear coefficient over hardness), typically 1e-15 to 1e-11"))
            w.archard_constant = *x;
        else
            ok = false;
    }
    if (auto n = m.get("normal_energy")) {
        if (auto x = choice(*n, {"loading_only", "all_steps"}))
            w.normal_energy =
                *x == "all_steps" ? NormalEnergyDef::AllSteps : NormalEnergyDef::LoadingOnly;
        else
            ok = false;
    }
    const auto deform_v = m.get("deform");
    if (deform_v) {
        if (auto x = boolean(*deform_v))
            w.deform = *x;
        else
            ok = false;
    }
    if (w.deform && w.archard_constant == 0.0 && ok)
        error_at(
            *deform_v,
            "deform moves the vertices by the Archard depth, which needs archard_constant > 0");
    for (const auto& [key, out, unit] : {std::tuple<const char*, double*, const char*>{
                                             "deform_scale", &w.deform_scale, "1 = the true depth"},
                                         {"deform_interval", &w.deform_interval, "s"}})
        if (auto n = m.get(key)) {
            if (!w.deform) {
                if (ok) error_key(*n, std::string(key) + " only applies with deform: true");
            } else if (auto x = positive(*n, unit)) {
                *out = *x;
            }
        }
    w.rank_by =
        w.archard_constant > 0.0 ? WearRankingDef::ArchardDepth : WearRankingDef::TangentialEnergy;
    if (auto n = m.get("rank_by")) {
        if (auto x = choice(*n, {"archard_depth", "normal_energy", "tangential_energy"})) {
            w.rank_by = *x == "archard_depth"   ? WearRankingDef::ArchardDepth
                        : *x == "normal_energy" ? WearRankingDef::NormalEnergy
                                                : WearRankingDef::TangentialEnergy;
            if (w.rank_by == WearRankingDef::ArchardDepth && w.archard_constant == 0.0 && ok)
                error_at(*n,
                         "rank_by: archard_depth needs archard_constant > 0 (there is no depth "
                         "without it)");
        }
    }
    if (auto n = m.get("region_fraction"))
        if (auto x = interval(*n, 0.0, false, 1.0, true)) w.region_fraction = *x;
    if (auto n = m.get("regions")) {
        if (auto x = integer(*n, 1, "an integer >= 1")) {
            if (*x > 100000)
                error_at(*n, "regions " + n->node.Scalar() + " is too large (at most 100000)");
            else
                w.regions = static_cast<int>(*x);
        }
    }
    d.wear = w;
}

void Loader::read_joint(const Val& v, JointDef& j) {
    MapReader m(*this, v, "a joint (a map with type: hinge, slider or fixed, ...)");
    if (!m.ok()) return;
    const Keys hinge = {"type", "axis", "point", "limits"};
    const Keys slider = {"type", "axis", "limits", "stiffness", "damping", "rest"};
    const Keys fixed = {"type"};
    const Keys all = {"type", "axis", "point", "limits", "stiffness", "damping", "rest"};
    std::optional<std::string> type;
    if (auto n = m.require("type", "hinge, slider or fixed"))
        type = choice(*n, {"hinge", "slider", "fixed"});
    if (!type) {
        m.check_keys(all);
        return;
    }
    m.check_keys(*type == "hinge" ? hinge : (*type == "slider" ? slider : fixed),
                 "a " + *type + " joint", all);
    if (*type == "fixed") {
        j.kind = JointKindDef::Fixed;
        return;
    }
    const bool is_hinge = *type == "hinge";
    j.kind = is_hinge ? JointKindDef::Hinge : JointKindDef::Slider;
    if (auto n = m.require("axis", is_hinge ? "the hinge axis, world, a non-zero 3-vector"
                                            : "the sliding direction, world, a non-zero 3-vector"))
        if (auto x = direction(*n)) j.axis = *x;
    if (is_hinge)
        if (auto n = m.require("point", "a point on the hinge axis, world, m"))
            if (auto x = vec3(*n)) j.point = *x;
    const std::string unit = is_hinge ? "rad" : "m";
    if (auto n = m.get("limits")) {
        if (!n->node.IsSequence() || n->node.size() != 2) {
            error_at(*n, "expected a list of 2 numbers [lower, upper] (" + unit + "), got " +
                             describe(n->node));
        } else {
            const Val lo{n->node[0], n->path + "[0]", value_mark(*n)};
            const Val hi{n->node[1], n->path + "[1]", value_mark(*n)};
            const auto a = number(lo, "a number (" + unit + ")");
            const auto b = number(hi, "a number (" + unit + ")");
            if (a && b && !(*a < *b)) {
                error_at(*n, "limits: lower " + num_text(*a) + " must be < upper " + num_text(*b) +
                                 " (" + unit + ")");
            } else if (a && b) {
                j.lower = *a;
                j.upper = *b;
            }
        }
    }
    if (is_hinge) return;
    if (auto n = m.get("stiffness"))
        if (auto x = non_negative(*n, "N/m")) j.stiffness = *x;
    if (auto n = m.get("damping"))
        if (auto x = non_negative(*n, "N s/m")) j.damping = *x;
    if (auto n = m.get("rest"))
        if (auto x = number(*n, "a number (m)")) j.rest = *x;
}

void Loader::read_body(const Val& v, WallDef& w, const std::optional<Val>& motion,
                       const std::optional<std::string>& type) {
    MapReader m(*this, v, "a body (a map with kind, mass or density, joint, ...)");
    if (!m.ok()) return;
    BodyDef b;
    b.where = location(v.key_mark, v.path);
    const Keys any_kind = {"kind", "mass", "density", "center_of_mass", "inertia", "rigid_every"};
    Keys all = any_kind;
    for (const char* k : {"gravity", "force", "torque", "velocity", "angular_velocity", "joint"})
        all.emplace_back(k);
    std::optional<std::string> kind = std::string("dynamic");
    if (auto n = m.get("kind")) kind = choice(*n, {"dynamic", "kinematic", "static"});
    if (!kind || *kind == "dynamic")
        m.check_keys(all);
    else
        m.check_keys(any_kind, "a " + *kind + " body", all);
    if (kind == "kinematic") b.kind = BodyKindDef::Kinematic;
    if (kind == "static") b.kind = BodyKindDef::Static;
    const bool dynamic = kind == "dynamic";
    // With an unknown wall type it is unknown whether there is a mesh to take mass from.
    const bool known_type = type.has_value();
    const bool mesh = type == "mesh";

    const std::string no_mesh =
        known_type && !mesh ? "a " + *type + " wall has no mesh to compute it from" : "";
    const auto mass_v =
        dynamic && known_type && !mesh ? m.require("mass", "kg > 0; " + no_mesh) : m.get("mass");
    const auto density_v = m.get("density");
    if (mass_v)
        if (auto x = positive(*mass_v, "kg")) b.mass = *x;
    if (density_v) {
        if (known_type && !mesh)
            error_key(*density_v,
                      "density only applies to mesh walls (mass = density x the closed mesh's "
                      "volume); give a " +
                          *type + " wall's body its mass and inertia");
        else if (mass_v)
            error_key(*density_v, "give either mass or density, not both");
        else if (auto x = positive(*density_v, "kg/m^3"))
            b.density = *x;
    }
    if (dynamic && mesh && !mass_v && !density_v)
        m.error_here(
            "a dynamic body needs 'mass' (kg) or 'density' (kg/m^3, mass = density x the "
            "mesh's volume)");
    if (auto n = m.get("center_of_mass"))
        if (auto x = vec3(*n)) b.center_of_mass = *x;
    const auto inertia_v = dynamic && known_type && !mesh
                               ? m.require("inertia", "3 principal moments, kg m^2; " + no_mesh)
                               : m.get("inertia");
    if (inertia_v) {
        if (auto x = vec3(*inertia_v)) {
            const double i0 = x->x, i1 = x->y, i2 = x->z;
            // Principal moments of a rigid body satisfy the triangle inequality
            // (equality for a flat lamina), within rounding.
            const double slack = 1e-9 * (i0 + i1 + i2);
            if (!(i0 > 0.0 && i1 > 0.0 && i2 > 0.0))
                error_at(*inertia_v, "inertia " + vec_text(*x) +
                                         " must be 3 positive principal moments (kg m^2)");
            else if (i0 > i1 + i2 + slack || i1 > i0 + i2 + slack || i2 > i0 + i1 + slack)
                error_at(*inertia_v,
                         "inertia " + vec_text(*x) +
                             " is not a rigid body's: each principal moment must be at most "
                             "the sum of the other two");
            else
                b.inertia = *x;
        }
    }
    if (auto n = m.get("rigid_every")) {
        if (auto x = integer(*n, 1, "an integer >= 1")) {
            if (*x > INT_MAX)
                error_at(*n, "rigid_every " + n->node.Scalar() + " is too large");
            else
                b.rigid_every = static_cast<int>(*x);
        }
    }
    if (dynamic) {
        if (auto n = m.get("gravity"))
            if (auto x = boolean(*n)) b.gravity = *x;
        for (const auto& [key, out] : {std::pair<const char*, Vec3*>{"force", &b.force},
                                       {"torque", &b.torque},
                                       {"velocity", &b.velocity},
                                       {"angular_velocity", &b.angular_velocity}})
            if (auto n = m.get(key))
                if (auto x = vec3(*n)) *out = *x;
        if (auto n = m.get("joint")) read_joint(*n, b.joint);
    }
    if (motion && kind == "dynamic")
        error_key(*motion,
                  "wall '" + w.name + "' has a dynamic body (" +
                      (m.has("kind") ? "body.kind: dynamic" : "body.kind defaults to dynamic") +
                      "), which moves under the forces on it and cannot also have a motion; "
                      "use body kind: kinematic for prescribed motion");
    else if (motion && kind == "static")
        error_key(*motion, "wall '" + w.name +
                               "' has a static body, which never moves; use body kind: "
                               "kinematic for prescribed motion");
    w.body = std::move(b);
}

void Loader::read_wall(const Val& item, std::size_t k, Scene& s) {
    MapReader m(*this, item, "a wall (a map with type, material, ...)");
    if (!m.ok()) return;
    const Keys common = {"name", "type",       "material", "motion", "conveyor_velocity",
                         "body", "temperature"};
    const Keys plane = {"point", "normal"}, box = {"min", "max"},
               cylinder = {"center", "axis", "radius", "length", "caps"},
               mesh = {"file", "scale", "rotate", "translate", "wear"};
    Keys all = common;
    for (const Keys* g : {&plane, &box, &cylinder, &mesh})
        all.insert(all.end(), g->begin(), g->end());

    WallDef d;
    d.where = location(item.key_mark, item.path);
    d.name = "wall" + std::to_string(k);
    if (auto n = m.get("name")) {
        if (auto x = name(*n)) {
            d.name = *x;
            unique_name(wall_names_, "wall", *x, *n, true, item.path);
        }
    } else {
        unique_name(wall_names_, "wall", d.name, item, false, item.path);
    }
    std::optional<std::string> type;
    if (auto n = m.require("type", "plane, box, cylinder or mesh"))
        type = choice(*n, {"plane", "box", "cylinder", "mesh"});
    if (!type) {
        m.check_keys(all);
    } else {
        Keys allowed = common;
        const Keys& own = *type == "plane"  ? plane
                          : *type == "box"  ? box
                          : *type == "mesh" ? mesh
                                            : cylinder;
        allowed.insert(allowed.end(), own.begin(), own.end());
        m.check_keys(allowed, "a " + *type + " wall", all);
    }
    if (auto n = m.require("material", "a name from materials"))
        if (auto x = material_ref(*n)) {
            d.material = *x;
            wall_uses_.push_back({*x, "wall '" + d.name + "'"});
        }
    if (type == "plane") {
        d.kind = WallKind::Plane;
        if (auto n = m.require("point", "a point on the plane, m"))
            if (auto x = vec3(*n)) d.point = *x;
        if (auto n = m.require("normal", "points towards the particles' side"))
            if (auto x = direction(*n)) d.normal = *x;
    } else if (type == "box") {
        d.kind = WallKind::Box;
        const auto lo = m.require("min", "lower corner, m");
        const auto hi = m.require("max", "upper corner, m");
        std::optional<Vec3> a, b;
        if (lo) a = vec3(*lo);
        if (hi) b = vec3(*hi);
        if (a) d.min = *a;
        if (b) d.max = *b;
        if (a && b) check_min_below_max(*lo, *a, *b);
    } else if (type == "cylinder") {
        d.kind = WallKind::Cylinder;
        if (auto n = m.require("center", "centre of the axis segment, m"))
            if (auto x = vec3(*n)) d.center = *x;
        if (auto n = m.require("axis", "a non-zero 3-vector"))
            if (auto x = direction(*n)) d.axis = *x;
        if (auto n = m.require("radius", "m, > 0"))
            if (auto x = positive(*n, "m")) d.radius = *x;
        if (auto n = m.require("length", "m, > 0"))
            if (auto x = positive(*n, "m")) d.length = *x;
        if (auto n = m.get("caps"))
            if (auto x = boolean(*n)) d.caps = *x;
    } else if (type == "mesh") {
        d.kind = WallKind::Mesh;
        read_mesh(m, d);
    }
    if (auto n = m.get("conveyor_velocity"))
        if (auto x = vec3(*n)) d.conveyor_velocity = *x;
    const auto motion = m.get("motion");
    if (motion) read_motion(*motion, d.motion);
    if (auto n = m.get("body")) read_body(*n, d, motion, type);
    if (type == "mesh")
        if (auto n = m.get("wear")) {
            read_wear(*n, d);
            if (d.wear && d.wear->deform && d.body && d.body->kind == BodyKindDef::Dynamic)
                error_key(
                    *n, "wall '" + d.name +
                            "' has a dynamic body, whose mass properties Bullet keeps fixed: wear "
                            "deform is only for fixed, prescribed-motion or kinematic mesh walls");
        }
    if (auto n = m.get("temperature")) {
        d.temperature = temperature(*n, "a wall");
        if (d.temperature && !d.material.empty())
            heated_wall_uses_.push_back({d.material, "wall '" + d.name + "'"});
    }
    s.walls.push_back(std::move(d));
}

void Loader::read_region(const Val& v, RegionDef& r) {
    MapReader m(*this, v, "a region (a map with type: box or cylinder, ...)");
    if (!m.ok()) return;
    const Keys box = {"type", "min", "max"},
               cylinder = {"type", "center", "axis", "radius", "length"};
    const Keys all = {"type", "min", "max", "center", "axis", "radius", "length"};
    std::optional<std::string> type;
    if (auto n = m.require("type", "box or cylinder")) type = choice(*n, {"box", "cylinder"});
    if (!type)
        m.check_keys(all);
    else
        m.check_keys(*type == "box" ? box : cylinder, "a " + *type + " region", all);
    if (type == "box") {
        r.kind = RegionKind::Box;
        const auto lo = m.require("min", "lower corner, m");
        const auto hi = m.require("max", "upper corner, m");
        std::optional<Vec3> a, b;
        if (lo) a = vec3(*lo);
        if (hi) b = vec3(*hi);
        if (a) r.min = *a;
        if (b) r.max = *b;
        if (a && b) check_min_below_max(*lo, *a, *b);
    } else if (type == "cylinder") {
        r.kind = RegionKind::Cylinder;
        if (auto n = m.require("center", "centre of the axis segment, m"))
            if (auto x = vec3(*n)) r.center = *x;
        if (auto n = m.require("axis", "a non-zero 3-vector"))
            if (auto x = direction(*n)) r.axis = *x;
        if (auto n = m.require("radius", "m, > 0"))
            if (auto x = positive(*n, "m")) r.radius = *x;
        if (auto n = m.require("length", "m, > 0"))
            if (auto x = positive(*n, "m")) r.length = *x;
    }
}

void Loader::read_distribution(const Val& v, SizeDistributionDef& d) {
    if (v.node.IsScalar()) {
        d.kind = DistributionKind::Constant;
        if (auto x = positive(v, "m")) d.value = *x;
        return;
    }
    MapReader m(*this, v, "a radius: a number (m) or a map with 'distribution'");
    if (!m.ok()) return;
    const std::map<std::string, Keys> keys = {
        {"constant", {"distribution", "value"}},
        {"uniform", {"distribution", "min", "max"}},
        {"normal", {"distribution", "mean", "std", "min", "max"}},
        {"lognormal", {"distribution", "median", "sigma", "min", "max"}},
        {"discrete", {"distribution", "values", "mass_fractions"}}};
    const Keys kinds = {"constant", "uniform", "normal", "lognormal", "discrete"};
    Keys all = {"distribution", "value",  "min",   "max",    "mean",
                "std",          "median", "sigma", "values", "mass_fractions"};
    std::optional<std::string> kind;
    if (auto n = m.require("distribution", join(kinds))) kind = choice(*n, kinds);
    if (!kind) {
        m.check_keys(all);
        return;
    }
    m.check_keys(keys.at(*kind), "a " + *kind + " distribution", all);

    auto req_positive = [&](const std::string& key, double& out) -> bool {
        if (auto n = m.require(key, "m, > 0"))
            if (auto x = positive(*n, "m")) {
                out = *x;
                return true;
            }
        return false;
    };
    // For the truncated distributions: 0 < min < centre < max.
    auto check_bounds = [&](const std::string& centre_key, double centre, bool centre_ok,
                            bool min_ok, bool max_ok) {
        if (min_ok && max_ok && !(d.min < d.max)) {
            error_at(*m.get("min"), "min " + num_text(d.min) + " must be < max " + num_text(d.max));
            return;
        }
        if (centre_ok && min_ok && max_ok && !(d.min < centre && centre < d.max))
            error_at(*m.get(centre_key), centre_key + " " + num_text(centre) +
                                             " must lie strictly between min " + num_text(d.min) +
                                             " and max " + num_text(d.max));
    };

    if (*kind == "constant") {
        d.kind = DistributionKind::Constant;
        req_positive("value", d.value);
    } else if (*kind == "uniform") {
        d.kind = DistributionKind::Uniform;
        const bool a = req_positive("min", d.min);
        const bool b = req_positive("max", d.max);
        if (a && b && !(d.min < d.max))
            error_at(*m.get("min"), "min " + num_text(d.min) + " must be < max " + num_text(d.max));
    } else if (*kind == "normal" || *kind == "lognormal") {
        const bool normal = *kind == "normal";
        d.kind = normal ? DistributionKind::Normal : DistributionKind::Lognormal;
        const std::string centre_key = normal ? "mean" : "median";
        const std::string spread_key = normal ? "std" : "sigma";
        double& centre = normal ? d.mean : d.median;
        double& spread = normal ? d.std_dev : d.sigma;
        const bool c = req_positive(centre_key, centre);
        if (auto n = m.require(spread_key, normal ? "standard deviation of the radius, m, > 0"
                                                  : "standard deviation of ln(radius), > 0"))
            if (auto x = positive(*n, normal ? "m" : "")) spread = *x;
        const bool a = req_positive("min", d.min);
        const bool b = req_positive("max", d.max);
        check_bounds(centre_key, centre, c, a, b);
    } else {
        d.kind = DistributionKind::Discrete;
        const auto vv = m.require("values", "list of radii, m");
        const auto wv = m.require("mass_fractions", "one per value, >= 0, summing to 1");
        std::optional<std::vector<Val>> vals, fracs;
        if (vv) vals = list(*vv, "radii (m)");
        if (wv) fracs = list(*wv, "mass fractions");
        if (vals) {
            if (vals->empty()) error_at(*vv, "values must list at least one radius");
            for (const Val& e : *vals) {
                const auto x = positive(e, "m");
                d.values.push_back(x.value_or(0.0));
            }
        }
        if (fracs) {
            double sum = 0.0;
            bool all_ok = true;
            for (const Val& e : *fracs) {
                const auto x = non_negative(e, "");
                all_ok = all_ok && x.has_value();
                d.mass_fractions.push_back(x.value_or(0.0));
                sum += x.value_or(0.0);
            }
            if (all_ok && !fracs->empty() && !(std::fabs(sum - 1.0) <= 1e-6))
                error_at(*wv, "mass_fractions sum to " + num_text(sum) +
                                  "; they must sum to 1 (within 1e-6)");
        }
        if (vals && fracs && vals->size() != fracs->size())
            error_at(*wv, "mass_fractions has " + std::to_string(fracs->size()) +
                              " entries but values has " + std::to_string(vals->size()) +
                              "; give one mass fraction per radius");
    }
}

void Loader::read_particles(const Val& item, std::size_t k, Scene& s) {
    MapReader m(*this, item,
                "a particle source (a map with material, radius, fill/stream/file, ...)");
    if (!m.ok()) return;
    m.check_keys(
        {"name", "material", "radius", "velocity", "fill", "stream", "file", "temperature"});
    ParticleSourceDef d;
    d.where = location(item.key_mark, item.path);
    d.name = "particles" + std::to_string(k);
    if (auto n = m.get("name")) {
        if (auto x = name(*n)) {
            d.name = *x;
            unique_name(source_names_, "particle source", *x, *n, true, item.path);
        }
    } else {
        unique_name(source_names_, "particle source", d.name, item, false, item.path);
    }
    if (auto n = m.require("material", "a name from materials"))
        if (auto x = material_ref(*n)) {
            d.material = *x;
            particle_uses_.push_back({*x, "particle source '" + d.name + "'"});
        }
    std::vector<std::pair<std::string, Val>> kinds;
    for (const char* key : {"fill", "stream", "file"})
        if (auto n = m.get(key)) kinds.emplace_back(key, *n);
    // The first one written is used; the others are reported.
    std::stable_sort(kinds.begin(), kinds.end(), [](const auto& a, const auto& b) {
        return a.second.key_mark.pos < b.second.key_mark.pos;
    });
    if (kinds.empty())
        error_key(item, "a particle source needs exactly one of 'fill', 'stream' or 'file'");
    for (std::size_t i = 1; i < kinds.size(); ++i)
        error_key(kinds[i].second,
                  "'" + kinds[i].first + "' cannot be combined with '" + kinds[0].first +
                      "'; a particle source has exactly one of 'fill', 'stream' or 'file'");
    const std::string kind = kinds.empty() ? std::string() : kinds[0].first;

    if (auto n = m.get("velocity")) {
        if (kind == "file")
            error_key(*n,
                      "velocity does not apply to a 'file' source: initial velocities come from "
                      "the CSV file's vx, vy, vz columns (0 where absent)");
        else if (auto x = vec3(*n))
            d.velocity = *x;
    }
    if (kind == "file") {
        if (auto n = m.get("radius"))
            error_key(*n,
                      "radius does not apply to a 'file' source: the radii come from the "
                      "CSV file's radius column");
    } else if (kind.empty()) {
        // Without a source kind it is unknown whether a radius is needed.
        if (auto n = m.get("radius")) read_distribution(*n, d.radius);
    } else if (auto n = m.require("radius", "a number in m, or a map with 'distribution'")) {
        read_distribution(*n, d.radius);
    }

    if (kind == "fill") {
        d.kind = SourceKind::Fill;
        MapReader f(*this, kinds[0].second, "a map with region and count or solid_fraction");
        if (f.ok()) {
            f.check_keys({"region", "count", "solid_fraction"});
            if (auto n = f.require("region", "where to place the particles"))
                read_region(*n, d.region);
            const auto c = f.get("count"), sf = f.get("solid_fraction");
            if (c && sf)
                error_key(*sf, "give either count or solid_fraction, not both");
            else if (!c && !sf)
                error(f.self().key_mark, f.self().path,
                      "missing 'count' or 'solid_fraction' (exactly one is required)");
            if (c)
                if (auto x = integer(*c, 1, "an integer >= 1"))
                    d.count = static_cast<std::uint64_t>(*x);
            if (sf)
                if (auto x = interval(*sf, 0.0, false, 0.6, true)) d.solid_fraction = *x;
        }
    } else if (kind == "stream") {
        d.kind = SourceKind::Stream;
        MapReader f(*this, kinds[0].second, "a map with region, mass_rate, start, stop");
        if (f.ok()) {
            f.check_keys({"region", "mass_rate", "start", "stop"});
            if (auto n = f.require("region", "where new particles appear"))
                read_region(*n, d.region);
            if (auto n = f.require("mass_rate", "kg/s, > 0"))
                if (auto x = positive(*n, "kg/s")) d.mass_rate = *x;
            std::optional<double> start = 0.0;
            if (auto n = f.get("start")) {
                start = non_negative(*n, "s");
                if (start) d.start = *start;
            }
            if (auto n = f.get("stop")) {
                const auto x = number(*n, "a number (s)");
                if (x && start && !(*x > *start))
                    error_at(*n, "stop " + n->node.Scalar() + " must be > start " +
                                     num_text(*start) + " (s)");
                else if (x)
                    d.stop = *x;
            }
        }
    } else if (kind == "file") {
        d.kind = SourceKind::File;
        if (auto x = existing_file(kinds[0].second, "a CSV file")) d.file = *x;
    }
    if (auto n = m.get("temperature")) d.temperature = temperature(*n, "a particle source");
    s.particles.push_back(std::move(d));
}

void Loader::read_output(const Val& v, OutputDef& o) {
    MapReader m(*this, v, "a map with every, log_every, plot, plots, energy_audit");
    if (!m.ok()) return;
    m.check_keys({"every", "log_every", "plot", "plots", "energy_audit"});
    if (auto n = m.get("plots"))
        if (auto items = list(*n, "plots (maps with file, x, y)"))
            for (const Val& item : *items) {
                MapReader p(*this, item, "a plot (a map with file, x, y, title, x_label, y_label)");
                if (!p.ok()) continue;
                p.check_keys({"file", "x", "y", "title", "x_label", "y_label"});
                PlotDef d;
                d.where = location(item.key_mark, item.path);
                if (auto f = p.require("file", "a PNG file name, e.g. torque.png"))
                    if (auto x = name(*f)) {
                        const bool plain =
                            x->find('/') == std::string::npos && x->find('\\') == std::string::npos;
                        if (!plain || x->size() < 5 || x->substr(x->size() - 4) != ".png")
                            error_at(*f,
                                     "expected a file name ending in .png (written in the output "
                                     "folder), got '" +
                                         *x + "'");
                        else
                            d.file = *x;
                    }
                std::optional<Val> x_list;
                if (auto f = p.get("x")) {
                    if (f->node.IsScalar()) {
                        if (auto x = name(*f)) d.x = *x;
                    } else if (auto cols =
                                   list(*f, "a column name, or one column name per y column")) {
                        for (const Val& c : *cols)
                            if (auto x = name(c)) d.x_each.push_back(*x);
                        if (!d.x_each.empty()) d.x = d.x_each.front();
                        x_list = *f;
                    }
                }
                if (auto f = p.require(
                        "y", "a column name or a list of them (series.csv or walls.csv)")) {
                    if (f->node.IsScalar()) {
                        if (auto x = name(*f)) d.y.push_back(*x);
                    } else if (auto cols = list(*f, "column names")) {
                        for (const Val& c : *cols)
                            if (auto x = name(c)) d.y.push_back(*x);
                        if (cols->empty()) error_at(*f, "expected at least one column name");
                    }
                }
                if (x_list && d.x_each.size() != d.y.size())
                    error_at(*x_list, "a list of x columns needs one per y column: " +
                                          std::to_string(d.x_each.size()) + " x and " +
                                          std::to_string(d.y.size()) + " y columns");
                if (auto f = p.get("x_label"))
                    if (auto x = text(*f, "an axis label")) d.x_label = *x;
                if (auto f = p.get("title"))
                    if (auto x = text(*f, "a title")) d.title = *x;
                if (auto f = p.get("y_label"))
                    if (auto x = text(*f, "an axis label")) d.y_label = *x;
                o.plots.push_back(std::move(d));
            }
    if (auto n = m.get("every"))
        if (auto x = non_negative(*n, "s")) o.every = *x;
    if (auto n = m.get("log_every"))
        if (auto x = non_negative(*n, "s")) o.log_every = *x;
    if (auto n = m.get("plot"))
        if (auto x = boolean(*n)) o.plot = *x;
    if (auto n = m.get("energy_audit"))
        if (auto x = boolean(*n)) o.energy_audit = *x;
}

void Loader::read_heat(const Val& v, Scene& s) {
    MapReader m(*this, v, "a map with model, initial_temperature, contact_radius");
    heat_on_ = true;  // also when malformed: its temperature keys are then not reported twice
    if (!m.ok()) return;
    m.check_keys({"model", "initial_temperature", "contact_radius"});
    HeatDef h;
    h.where = location(v.key_mark, v.path);
    if (auto n = m.require("model", "chaudhuri (EDEM) or rocky_linear (Rocky)"))
        if (auto x = choice(*n, {"chaudhuri", "rocky_linear"}))
            h.model = *x == "chaudhuri" ? HeatModelKind::Chaudhuri : HeatModelKind::RockyLinear;
    if (auto n = m.get("initial_temperature"))
        if (auto x = positive(*n, "K")) h.initial_temperature = *x;
    if (auto n = m.get("contact_radius"))
        if (auto x = choice(*n, {"harmonic", "geometric_mean"}))
            h.contact_radius =
                *x == "harmonic" ? HeatRadiusKind::Harmonic : HeatRadiusKind::GeometricMean;
    s.heat = h;
}

std::optional<double> Loader::temperature(const Val& v, const char* owner) {
    if (!heat_on_) {
        error_key(v, std::string("temperature of ") + owner +
                         " needs heat conduction: add a top-level 'heat' block (e.g. heat: {model: "
                         "chaudhuri})");
        return std::nullopt;
    }
    return positive(v, "K");
}

// With heat on, every particle material needs a conductivity and a specific
// heat, and every fixed-temperature wall's material a conductivity.
void Loader::check_heat(const Scene& s) {
    if (!s.heat) return;
    auto find = [&](const std::string& name) -> const MaterialDef* {
        for (const MaterialDef& m : s.materials)
            if (m.name == name) return &m;
        return nullptr;
    };
    std::set<std::pair<std::string, std::string>> reported;
    auto need = [&](const MaterialUse& use, bool has, const char* key, const char* unit) {
        const MaterialDef* m = find(use.material);
        if (!m || has || !reported.insert({use.material, key}).second) return;
        diagnostics.push_back({m->where, "material '" + use.material + "' has no " + key + " (" +
                                             unit + "), needed by heat conduction for " + use.who});
    };
    for (const MaterialUse& use : particle_uses_) {
        const MaterialDef* m = find(use.material);
        if (!m) continue;
        need(use, m->thermal_conductivity.has_value(), "thermal_conductivity", "W/(m K)");
        need(use, m->specific_heat.has_value(), "specific_heat", "J/(kg K)");
    }
    for (const MaterialUse& use : heated_wall_uses_) {
        const MaterialDef* m = find(use.material);
        if (m) need(use, m->thermal_conductivity.has_value(), "thermal_conductivity", "W/(m K)");
    }
}

void Loader::check_pairs(const std::optional<Val>& interactions, const Val& root) {
    std::vector<std::pair<std::pair<std::string, std::string>, std::string>> needed;
    std::set<std::pair<std::string, std::string>> seen;
    auto need = [&](const std::string& a, const std::string& b, std::string why) {
        const auto key = std::minmax(a, b);
        const std::pair<std::string, std::string> pair{key.first, key.second};
        if (seen.insert(pair).second) needed.emplace_back(pair, std::move(why));
    };
    for (std::size_t i = 0; i < particle_uses_.size(); ++i) {
        for (std::size_t j = i; j < particle_uses_.size(); ++j) {
            const MaterialUse &p = particle_uses_[i], &q = particle_uses_[j];
            need(p.material, q.material,
                 i == j ? "particles of " + p.who + " touch each other"
                        : "particles of " + p.who + " can touch those of " + q.who);
        }
    }
    for (const MaterialUse& p : particle_uses_)
        for (const MaterialUse& w : wall_uses_)
            need(p.material, w.material, "particles of " + p.who + " can touch " + w.who);

    if (!interactions) {
        std::string list_text;
        for (const auto& [pair, why] : needed)
            list_text +=
                (list_text.empty() ? "" : ", ") + ("[" + pair.first + ", " + pair.second + "]");
        error(
            root.key_mark, "interactions",
            "missing required key 'interactions' (a list of contact laws, one per material pair)" +
                (list_text.empty() ? std::string() : "; this scene needs the pairs " + list_text));
        return;
    }
    if (!interactions->node.IsSequence()) return;
    for (const auto& [pair, why] : needed) {
        if (defined_pairs_.count(pair)) continue;
        error_key(*interactions, "no interaction defined for the material pair [" + pair.first +
                                     ", " + pair.second + "], needed because " + why +
                                     "; add an entry with 'materials: [" + pair.first + ", " +
                                     pair.second + "]'");
    }
}

Scene Loader::run(const Node& root_node, const std::string& path) {
    Scene s;
    s.path = path;
    s.directory = directory_;
    s.name = fs::path(path).stem().string();
    const Val root{root_node, "", YAML::Mark()};
    if (root_node.IsNull()) {
        error(root.key_mark, "",
              "the scene file is empty; it must be a map that starts with 'grist: 1'");
        return s;
    }
    MapReader m(*this, root, "the scene to be a map of keys (grist, domain, time, materials, ...)");
    if (!m.ok()) return s;
    m.check_keys({"grist", "name", "seed", "gravity", "domain", "time", "neighbor", "materials",
                  "interactions", "walls", "particles", "output", "heat"});

    if (auto n = m.require("grist", "the format version; write 'grist: 1'")) {
        if (auto x = integer(*n, LLONG_MIN, "the format version 1")) {
            if (*x != kFormatVersion)
                error_at(*n, "format version " + n->node.Scalar() +
                                 " is not supported; this version of grist reads 'grist: 1'");
        }
    }
    if (auto n = m.get("name"))
        if (auto x = name(*n)) s.name = *x;
    if (auto n = m.get("seed")) {
        // Any 64-bit unsigned value is a valid seed, beyond the range of long long.
        const Node& sn = n->node;
        const bool plain = sn.IsScalar() && !is_quoted(sn);
        const std::string t = plain ? sn.Scalar() : std::string();
        std::uint64_t seed = 0;
        long long as_int = 0;
        const auto r = std::from_chars(t.data(), t.data() + t.size(), seed);
        if (plain && !t.empty() && r.ec == std::errc() && r.ptr == t.data() + t.size())
            s.seed = seed;
        else if (plain && parse_integer(t, as_int) && as_int >= 0)
            s.seed = static_cast<std::uint64_t>(as_int);
        else if (plain && parse_integer(t, as_int))
            error_at(*n, "seed " + t + " must be a non-negative integer");
        else
            error_at(*n, "expected a non-negative integer, got " + describe(sn));
    }
    if (auto n = m.get("gravity"))
        if (auto x = vec3(*n)) s.gravity = *x;
    if (auto n = m.require("domain", "a map with min and max corners, m")) {
        MapReader d(*this, *n, "a map with min and max");
        if (d.ok()) {
            d.check_keys({"min", "max"});
            const auto lo = d.require("min", "lower corner, m");
            const auto hi = d.require("max", "upper corner, m");
            std::optional<Vec3> a, b;
            if (lo) a = vec3(*lo);
            if (hi) b = vec3(*hi);
            if (a) s.domain_min = *a;
            if (b) s.domain_max = *b;
            if (a && b) check_min_below_max(*lo, *a, *b);
        }
    }
    if (auto n = m.require("time", "a map with duration, dt, characteristic_velocity"))
        read_time(*n, s);
    if (auto n = m.get("neighbor")) read_neighbor(*n, s);
    // Before walls and particles, whose `temperature` keys need it.
    if (auto n = m.get("heat")) read_heat(*n, s);
    if (auto n = m.require("materials", "a list of materials")) read_materials(*n, s);
    const auto inter = m.get("interactions");
    if (inter) read_interactions(*inter, s);
    if (auto n = m.get("walls")) {
        if (auto items = list(*n, "walls (maps with type, material, ...)"))
            for (std::size_t k = 0; k < items->size(); ++k) read_wall((*items)[k], k, s);
    }
    if (auto n = m.require("particles", "a list of particle sources")) {
        if (auto items =
                list(*n, "particle sources (maps with material, radius, fill/stream/file)")) {
            if (items->empty()) error_at(*n, "particles must list at least one particle source");
            for (std::size_t k = 0; k < items->size(); ++k) read_particles((*items)[k], k, s);
        }
    }
    if (auto n = m.get("output")) read_output(*n, s.output);
    check_pairs(inter, root);
    check_heat(s);
    return s;
}

// ---------------------------------------------------------------- overrides

// A copy of `n` built from fresh nodes, which carry no file position: that is
// how diagnostics recognise values that came from --set.
Node fresh_copy(const Node& n) {
    switch (n.Type()) {
        case YAML::NodeType::Scalar: {
            Node out(n.Scalar());
            out.SetTag(n.Tag());
            return out;
        }
        case YAML::NodeType::Sequence: {
            Node out(YAML::NodeType::Sequence);
            for (const Node& e : n) out.push_back(fresh_copy(e));
            return out;
        }
        case YAML::NodeType::Map: {
            Node out(YAML::NodeType::Map);
            for (auto it = n.begin(); it != n.end(); ++it)
                out.force_insert(fresh_copy(it->first), fresh_copy(it->second));
            return out;
        }
        case YAML::NodeType::Null:
        case YAML::NodeType::Undefined:
            break;
    }
    return Node(YAML::NodeType::Null);
}

struct Step {
    bool is_index = false;
    std::string key;
    std::size_t index = 0;
};

// "walls[0].motion.speed" -> walls, [0], motion, speed.
bool parse_key_path(const std::string& s, std::vector<Step>& steps, std::string& why) {
    std::size_t i = 0;
    while (true) {
        std::string key;
        while (i < s.size() && s[i] != '.' && s[i] != '[' && s[i] != ']') key += s[i++];
        if (key.empty()) {
            why = "empty key name at position " + std::to_string(i + 1);
            return false;
        }
        steps.push_back({false, key, 0});
        while (i < s.size() && s[i] == '[') {
            const std::size_t close = s.find(']', i);
            if (close == std::string::npos) {
                why = "'[' without a matching ']'";
                return false;
            }
            const std::string digits = s.substr(i + 1, close - i - 1);
            std::size_t index = 0;
            const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), index);
            if (digits.empty() || r.ec != std::errc() || r.ptr != digits.data() + digits.size()) {
                why = "list index '[" + digits + "]' is not a non-negative integer";
                return false;
            }
            steps.push_back({true, {}, index});
            i = close + 1;
        }
        if (i == s.size()) return true;
        if (s[i] != '.') {
            why = "unexpected '" + std::string(1, s[i]) + "' at position " + std::to_string(i + 1);
            return false;
        }
        ++i;
    }
}

// The value of `key` in map `map`, found without creating it (undefined if absent).
Node find_key(const Node& map, const std::string& key) {
    if (map.IsMap())
        for (auto it = map.begin(); it != map.end(); ++it)
            if (it->first.IsScalar() && it->first.Scalar() == key) return it->second;
    return Node(YAML::NodeType::Undefined);
}

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t");
    if (b == std::string::npos) return {};
    return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

void apply_override(Node& root, const std::string& item, std::vector<Diagnostic>& out) {
    const auto eq = item.find('=');
    const std::string key = trim(item.substr(0, eq));
    auto report = [&](const std::string& message) {
        out.push_back({SourceLocation{kOverrideFile, 0, 0, key.empty() ? item : key}, message});
    };
    if (eq == std::string::npos) {
        report("malformed override '" + item + "': expected KEY=VALUE, e.g. --set time.duration=2");
        return;
    }
    if (key.empty()) {
        report("malformed override '" + item + "': the key before '=' is empty");
        return;
    }
    std::vector<Step> steps;
    std::string why;
    if (!parse_key_path(key, steps, why)) {
        report("malformed override key '" + key + "': " + why +
               " (write keys as a.b.c, list entries as walls[0] or walls.NAME)");
        return;
    }
    Node value;
    try {
        value = fresh_copy(YAML::Load(item.substr(eq + 1)));
    } catch (const YAML::Exception& e) {
        report("value '" + item.substr(eq + 1) + "' is not valid YAML: " + e.msg);
        return;
    }
    Node cur;
    cur.reset(root);
    std::string walked;
    for (std::size_t i = 0; i < steps.size(); ++i) {
        const Step& st = steps[i];
        const bool last = i + 1 == steps.size();
        std::optional<std::size_t> index;
        if (st.is_index) {
            if (!cur.IsSequence()) {
                report("'" + walked + "' is " + describe(cur) + ", not a list, so [" +
                       std::to_string(st.index) + "] cannot be applied");
                return;
            }
            if (st.index >= cur.size()) {
                report("index [" + std::to_string(st.index) + "] is out of range: '" + walked +
                       "' has " + std::to_string(cur.size()) +
                       (cur.size() == 1 ? " entry" : " entries"));
                return;
            }
            index = st.index;
        } else if (cur.IsSequence()) {
            Keys names;
            for (std::size_t k = 0; k < cur.size(); ++k) {
                const Node n = find_key(cur[k], "name");
                if (n.IsDefined() && n.IsScalar()) {
                    names.push_back(n.Scalar());
                    if (!index && n.Scalar() == st.key) index = k;
                }
            }
            if (!index) {
                const auto near = closest(st.key, names);
                report("no entry named '" + st.key + "' in '" + walked + "'" +
                       (names.empty() ? std::string(" (its entries have no names)")
                                      : " (names: " + join(names) + ")") +
                       (near ? "; did you mean '" + *near + "'?" : std::string()) +
                       " Entries can also be addressed by position, as " + walked + "[0]");
                return;
            }
        }
        if (index) {
            walked += "[" + std::to_string(*index) + "]";
            if (last) {
                cur[*index] = value;
                return;
            }
            const Node next = cur[*index];
            cur.reset(next);
            continue;
        }
        if (!(cur.IsMap() || cur.IsNull())) {
            report("'" + walked + "' holds " + describe(cur) + ", not a map, so it has no key '" +
                   st.key + "'");
            return;
        }
        walked = child_path(walked, st.key);
        if (last) {
            cur[st.key] = value;
            return;
        }
        if (!find_key(cur, st.key).IsDefined()) {
            // Only maps are created on the way; a list entry must already exist.
            if (steps[i + 1].is_index) {
                report("'" + walked + "' does not exist, so [" +
                       std::to_string(steps[i + 1].index) + "] cannot be applied");
                return;
            }
            cur[st.key] = Node(YAML::NodeType::Map);
        }
        const Node next = cur[st.key];
        cur.reset(next);
    }
}

Scene finish(std::vector<Diagnostic> diags, Scene s) {
    if (diags.empty()) return s;
    std::stable_sort(diags.begin(), diags.end(), [](const Diagnostic& a, const Diagnostic& b) {
        if (a.where.line != b.where.line) return a.where.line < b.where.line;
        return a.where.column < b.where.column;
    });
    throw SceneError(std::move(diags));
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& path,
                  const std::vector<std::string>& overrides) {
    std::string directory = fs::path(path).parent_path().string();
    if (directory.empty()) directory = ".";
    Node root;
    try {
        root = YAML::Load(text);
    } catch (const YAML::ParserException& e) {
        const int line = e.mark.is_null() ? 0 : e.mark.line + 1;
        const int column = e.mark.is_null() ? 0 : e.mark.column + 1;
        throw SceneError({{SourceLocation{path, line, column, ""}, "YAML syntax error: " + e.msg}});
    } catch (const YAML::Exception& e) {
        throw SceneError({{SourceLocation{path, 0, 0, ""}, "cannot parse the scene: " + e.msg}});
    }
    std::vector<Diagnostic> override_diags;
    if (root.IsMap())
        for (const std::string& o : overrides) apply_override(root, o, override_diags);
    Loader loader(path, directory);
    Scene s = loader.run(root, path);
    std::vector<Diagnostic> all = std::move(override_diags);
    all.insert(all.end(), loader.diagnostics.begin(), loader.diagnostics.end());
    return finish(std::move(all), std::move(s));
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
    std::error_code ec;
    if (fs::is_directory(path, ec))
        throw SceneError({{SourceLocation{path, 0, 0, ""}, "is a directory, not a scene file"}});
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw SceneError(
            {{SourceLocation{path, 0, 0, ""},
              fs::exists(path, ec) ? "cannot read the scene file" : "scene file not found"}});
    std::ostringstream text;
    text << in.rdbuf();
    return parse_scene(text.str(), path, overrides);
}

}  // namespace grist::scene
