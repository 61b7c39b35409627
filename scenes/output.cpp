// Output writers: atomic file replacement, VTK XML particle frames with raw
// appended data, .pvd collections, CSV time series and particle files, a small
// JSON writer and gnuplot plotting through a script file (no shell).
#include "output.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <type_traits>

extern char** environ;

namespace grist::output {

std::string vtp_polydata_opening(double time, std::size_t points, const char* cell_kind,
                                 std::size_t cells) {
    std::string xml =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
        "byte_order=\"LittleEndian\">\n";
    xml += "  <PolyData>\n    <FieldData>\n";
    for (const char* name : {"TIME", "TimeValue"}) {
        xml += "      <DataArray type=\"Float64\" Name=\"";
        xml += name;
        xml += "\" NumberOfTuples=\"1\" format=\"ascii\">" + format_number(time) + "</DataArray>\n";
    }
    xml += "    </FieldData>\n    <Piece NumberOfPoints=\"" + std::to_string(points) +
           "\" NumberOf" + cell_kind + "=\"" + std::to_string(cells) + "\">\n      <Points>\n";
    xml += "        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    return xml;
}

namespace fs = std::filesystem;

namespace {

void append_number(std::string& out, double value) {
    std::array<char, 32> buf{};
    const auto r =
        std::to_chars(buf.data(), buf.data() + buf.size(), value, std::chars_format::general, 17);
    out.append(buf.data(), r.ptr);
}

template <class T>
void append_integer(std::string& out, T value) {
    std::array<char, 24> buf{};
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), value);
    out.append(buf.data(), r.ptr);
}

fs::path with_suffix(const fs::path& p, const char* suffix) {
    fs::path q = p;
    q += suffix;
    return q;
}

void remove_quietly(const fs::path& p) {
    std::error_code ec;
    fs::remove(p, ec);
}

void rename_into_place(const fs::path& tmp, const fs::path& target) {
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) {
        remove_quietly(tmp);
        throw std::runtime_error("cannot replace " + target.string() + ": " + ec.message());
    }
}

// Characters that would split a CSV field or a header name.
bool is_csv_safe(std::string_view s) {
    if (s.empty()) return false;
    for (const char c : s)
        if (c == ',' || c == '"' || c == '\n' || c == '\r') return false;
    return true;
}

void append_xml_attribute(std::string& out, std::string_view s) {
    for (const char c : s) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&apos;";
                break;
            case '\n':
                out += "&#10;";
                break;
            case '\r':
                out += "&#13;";
                break;
            case '\t':
                out += "&#9;";
                break;
            default:
                out += c;
        }
    }
}

void append_json_string(std::string& out, std::string_view s) {
    out += '"';
    for (const char c : s) {
        const auto u = static_cast<unsigned char>(c);
        switch (c) {
            case '"':
                out += "\\\"";
                break;
            case '\\':
                out += "\\\\";
                break;
            case '\n':
                out += "\\n";
                break;
            case '\r':
                out += "\\r";
                break;
            case '\t':
                out += "\\t";
                break;
            case '\b':
                out += "\\b";
                break;
            case '\f':
                out += "\\f";
                break;
            default:
                if (u < 0x20) {
                    static constexpr char hex[] = "0123456789abcdef";
                    out += "\\u00";
                    out += hex[u >> 4];
                    out += hex[u & 0xF];
                } else {
                    out += c;
                }
        }
    }
    out += '"';
}

void check_store(const ParticleStore& p) {
    const std::size_t n = p.size();
    if (p.position.size() != n || p.velocity.size() != n || p.angular_velocity.size() != n ||
        p.force.size() != n || p.radius.size() != n || p.material.size() != n ||
        (p.thermal && p.temperature.size() != n))
        throw std::invalid_argument("particle store arrays have inconsistent lengths");
}

void write_bytes(std::ostream& os, const void* data, std::size_t bytes) {
    if (bytes == 0) return;
    os.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
}

template <class T>
void write_pod(std::ostream& os, const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    write_bytes(os, &value, sizeof(T));
}

}  // namespace

std::string format_number(double value) {
    std::string s;
    append_number(s, value);
    return s;
}

void write_file_atomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
    const fs::path tmp = with_suffix(path, ".tmp");
    {
        std::vector<char> buffer(std::size_t{1} << 16);
        std::ofstream os;
        os.rdbuf()->pubsetbuf(buffer.data(), static_cast<std::streamsize>(buffer.size()));
        os.open(tmp, std::ios::binary | std::ios::trunc);
        if (!os) {
            const int err = errno;
            throw std::runtime_error("cannot open " + tmp.string() + " for writing (target " +
                                     path.string() + "): " + std::strerror(err));
        }
        try {
            write(os);
        } catch (...) {
            os.close();
            remove_quietly(tmp);
            throw;
        }
        os.flush();
        const bool ok = static_cast<bool>(os);
        os.close();
        if (!ok || os.fail()) {
            remove_quietly(tmp);
            throw std::runtime_error("cannot write " + path.string() + " (via " + tmp.string() +
                                     ")");
        }
    }
    rename_into_place(tmp, path);
}

void write_file_atomically(const fs::path& path, std::string_view contents) {
    write_file_atomically(
        path, [contents](std::ostream& os) { write_bytes(os, contents.data(), contents.size()); });
}

// ---------------------------------------------------------------- VTP

void write_particles_vtp(const fs::path& file, const ParticleStore& p, double time) {
    check_store(p);
    static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3> &&
                      std::is_trivially_copyable_v<Vec3>,
                  "Vec3 arrays are written as packed triples of doubles");
    const std::size_t n = p.size();

    enum class Source { Memory, Connectivity, Offsets };
    struct Array {
        const char* name;
        const char* type;
        int components;
        Source source;
        const void* data;
        std::uint64_t bytes;
        std::uint64_t offset;
    };
    const std::uint64_t n64 = n;
    auto vec3 = [&](const char* name, const std::vector<Vec3>& v) {
        return Array{name, "Float64", 3, Source::Memory, v.data(), n64 * sizeof(Vec3), 0};
    };
    // Order: PointData, Points, Verts, as in the XML below. A thermal store
    // (heat conduction on) adds its temperature after the force.
    std::vector<Array> arrays = {{
        {"id", "UInt64", 1, Source::Memory, p.id.data(), n64 * sizeof(ParticleId), 0},
        {"radius", "Float64", 1, Source::Memory, p.radius.data(), n64 * sizeof(double), 0},
        {"material", "UInt16", 1, Source::Memory, p.material.data(), n64 * sizeof(std::uint16_t),
         0},
        vec3("velocity", p.velocity),
        vec3("angular_velocity", p.angular_velocity),
        vec3("force", p.force),
    }};
    if (p.thermal)
        arrays.push_back({"temperature", "Float64", 1, Source::Memory, p.temperature.data(),
                          n64 * sizeof(double), 0});
    const std::size_t point_data = arrays.size();
    arrays.push_back(vec3("Points", p.position));
    arrays.push_back(
        {"connectivity", "Int64", 1, Source::Connectivity, nullptr, n64 * sizeof(std::int64_t), 0});
    arrays.push_back(
        {"offsets", "Int64", 1, Source::Offsets, nullptr, n64 * sizeof(std::int64_t), 0});
    static_assert(sizeof(ParticleId) == 8);
    std::uint64_t offset = 0;
    for (Array& a : arrays) {
        a.offset = offset;
        offset += sizeof(std::uint64_t) + a.bytes;
    }

    std::string xml;
    xml.reserve(2048);
    auto data_array = [&](const Array& a, const char* indent) {
        xml += indent;
        xml += "<DataArray type=\"";
        xml += a.type;
        xml += "\" Name=\"";
        xml += a.name;
        xml += '"';
        if (a.components != 1) {
            xml += " NumberOfComponents=\"";
            append_integer(xml, a.components);
            xml += '"';
        }
        xml += " format=\"appended\" offset=\"";
        append_integer(xml, a.offset);
        xml += "\"/>\n";
    };
    const char* byte_order =
        std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";
    xml += "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"";
    xml += byte_order;
    xml += "\" header_type=\"UInt64\">\n  <PolyData>\n    <FieldData>\n";
    for (const char* name : {"TIME", "TimeValue"}) {
        xml += "      <DataArray type=\"Float64\" Name=\"";
        xml += name;
        xml += "\" NumberOfTuples=\"1\" format=\"ascii\">";
        append_number(xml, time);
        xml += "</DataArray>\n";
    }
    xml += "    </FieldData>\n    <Piece NumberOfPoints=\"";
    append_integer(xml, n64);
    xml += "\" NumberOfVerts=\"";
    append_integer(xml, n64);
    xml += "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
    xml += "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
    for (std::size_t k = 0; k < point_data; ++k) data_array(arrays[k], "        ");
    xml += "      </PointData>\n      <Points>\n";
    data_array(arrays[point_data], "        ");
    xml += "      </Points>\n      <Verts>\n";
    data_array(arrays[point_data + 1], "        ");
    data_array(arrays[point_data + 2], "        ");
    xml += "      </Verts>\n    </Piece>\n  </PolyData>\n  <AppendedData encoding=\"raw\">\n   _";

    write_file_atomically(file, [&](std::ostream& os) {
        write_bytes(os, xml.data(), xml.size());
        std::array<std::int64_t, 4096> chunk{};
        for (const Array& a : arrays) {
            write_pod(os, a.bytes);
            if (a.source == Source::Memory) {
                write_bytes(os, a.data, a.bytes);
                continue;
            }
            // Vertex cells: cell i is the single point i, ending at offset i + 1.
            const std::int64_t shift = a.source == Source::Offsets ? 1 : 0;
            for (std::size_t start = 0; start < n; start += chunk.size()) {
                const std::size_t count = std::min(chunk.size(), n - start);
                for (std::size_t k = 0; k < count; ++k)
                    chunk[k] = static_cast<std::int64_t>(start + k) + shift;
                write_bytes(os, chunk.data(), count * sizeof(std::int64_t));
            }
        }
        static constexpr std::string_view tail = "\n  </AppendedData>\n</VTKFile>\n";
        write_bytes(os, tail.data(), tail.size());
    });
}

// ---------------------------------------------------------------- PVD

PvdSeries::PvdSeries(fs::path pvd_file) : path_(std::move(pvd_file)) {}

void PvdSeries::add(double time, const std::string& relative_file, int part) {
    frames_.push_back({time, relative_file, part});
    std::string text;
    text.reserve(160 + frames_.size() * (80 + relative_file.size()));
    text += "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n";
    text += "  <Collection>\n";
    for (const Frame& f : frames_) {
        text += "    <DataSet timestep=\"";
        append_number(text, f.time);
        text += "\" group=\"\" part=\"";
        text += std::to_string(f.part);
        text += "\" file=\"";
        append_xml_attribute(text, f.file);
        text += "\"/>\n";
    }
    text += "  </Collection>\n</VTKFile>\n";
    try {
        write_file_atomically(path_, text);
    } catch (...) {
        frames_.pop_back();  // keep frames() equal to what the file lists
        throw;
    }
}

// ---------------------------------------------------------------- CSV

TimeSeriesCsv::TimeSeriesCsv(fs::path file, std::vector<std::string> columns)
    : path_(std::move(file)), columns_(std::move(columns)) {
    if (columns_.empty())
        throw std::invalid_argument("time series " + path_.string() + " needs at least one column");
    for (std::size_t k = 0; k < columns_.size(); ++k) {
        if (!is_csv_safe(columns_[k]))
            throw std::invalid_argument("time series " + path_.string() + ": column name \"" +
                                        columns_[k] +
                                        "\" must be non-empty without commas, quotes or line "
                                        "breaks");
        if (k > 0) text_ += ',';
        text_ += columns_[k];
    }
    text_ += '\n';
}

void TimeSeriesCsv::add_row(const std::vector<double>& values) {
    if (values.size() != columns_.size())
        throw std::invalid_argument("time series " + path_.string() + ": row has " +
                                    std::to_string(values.size()) + " values, expected " +
                                    std::to_string(columns_.size()));
    for (std::size_t k = 0; k < values.size(); ++k) {
        if (k > 0) text_ += ',';
        append_number(text_, values[k]);
    }
    text_ += '\n';
    ++rows_;
}

void TimeSeriesCsv::flush() {
    write_file_atomically(path_, text_);
}

void write_particles_csv(const fs::path& file, const ParticleStore& p,
                         const std::vector<std::string>& material_names) {
    check_store(p);
    for (const std::string& name : material_names)
        if (!is_csv_safe(name))
            throw std::invalid_argument("material name \"" + name +
                                        "\" cannot be written to a particle CSV");
    for (std::size_t i = 0; i < p.size(); ++i)
        if (p.material[i] >= material_names.size())
            throw std::out_of_range("particle " + std::to_string(p.id[i]) + " has material " +
                                    std::to_string(p.material[i]) + " but only " +
                                    std::to_string(material_names.size()) +
                                    " material names were given");

    write_file_atomically(file, [&](std::ostream& os) {
        std::string buf = p.thermal ? "x,y,z,radius,material,vx,vy,vz,temperature\n"
                                    : "x,y,z,radius,material,vx,vy,vz\n";
        buf.reserve(std::size_t{1} << 17);
        for (std::size_t i = 0; i < p.size(); ++i) {
            const Vec3& x = p.position[i];
            const Vec3& v = p.velocity[i];
            for (const double d : {x.x, x.y, x.z, p.radius[i]}) {
                append_number(buf, d);
                buf += ',';
            }
            buf += material_names[p.material[i]];
            for (const double d : {v.x, v.y, v.z}) {
                buf += ',';
                append_number(buf, d);
            }
            if (p.thermal) {
                buf += ',';
                append_number(buf, p.temperature[i]);
            }
            buf += '\n';
            if (buf.size() > (std::size_t{1} << 16)) {
                write_bytes(os, buf.data(), buf.size());
                buf.clear();
            }
        }
        write_bytes(os, buf.data(), buf.size());
    });
}

// ---------------------------------------------------------------- JSON

void JsonObject::put(std::string key, std::string scalar, long child) {
    for (Entry& e : entries_) {
        if (e.key == key) {
            e.scalar = std::move(scalar);
            e.child = child;
            return;
        }
    }
    entries_.push_back({std::move(key), std::move(scalar), child});
}

void JsonObject::set(std::string key, double value) {
    put(std::move(key), std::isfinite(value) ? format_number(value) : std::string("null"), -1);
}

void JsonObject::set(std::string key, bool value) {
    put(std::move(key), value ? "true" : "false", -1);
}

void JsonObject::set(std::string key, std::string value) {
    std::string s;
    append_json_string(s, value);
    put(std::move(key), std::move(s), -1);
}

void JsonObject::set(std::string key, const JsonObject& value) {
    // Replacing a nested object leaves the old child unreferenced in
    // children_; dump() only follows entries, so that is harmless.
    JsonObject copy = value;  // value may be *this
    children_.push_back(std::move(copy));
    put(std::move(key), std::string(), static_cast<long>(children_.size() - 1));
}

void JsonObject::set(std::string key, const std::vector<double>& values) {
    std::string s = "[";
    for (std::size_t k = 0; k < values.size(); ++k) {
        if (k > 0) s += ", ";
        if (std::isfinite(values[k]))
            append_number(s, values[k]);
        else
            s += "null";
    }
    s += ']';
    put(std::move(key), std::move(s), -1);
}

void JsonObject::set_signed(std::string key, std::int64_t value) {
    std::string s;
    append_integer(s, value);
    put(std::move(key), std::move(s), -1);
}

void JsonObject::set_unsigned(std::string key, std::uint64_t value) {
    std::string s;
    append_integer(s, value);
    put(std::move(key), std::move(s), -1);
}

bool JsonObject::contains(std::string_view key) const {
    for (const Entry& e : entries_)
        if (e.key == key) return true;
    return false;
}

void JsonObject::dump_into(std::string& out, int indent) const {
    if (entries_.empty()) {
        out += "{}";
        return;
    }
    const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
    out += "{\n";
    for (std::size_t k = 0; k < entries_.size(); ++k) {
        const Entry& e = entries_[k];
        out += pad;
        append_json_string(out, e.key);
        out += ": ";
        if (e.child >= 0)
            children_[static_cast<std::size_t>(e.child)].dump_into(out, indent + 2);
        else
            out += e.scalar;
        if (k + 1 < entries_.size()) out += ',';
        out += '\n';
    }
    out.append(static_cast<std::size_t>(indent), ' ');
    out += '}';
}

std::string JsonObject::dump() const {
    std::string out;
    dump_into(out, 0);
    return out;
}

void write_json(const fs::path& file, const JsonObject& value) {
    std::string text = value.dump();
    text += '\n';
    write_file_atomically(file, text);
}

// ---------------------------------------------------------------- plot

namespace {

// A gnuplot single-quoted string literal: no escapes are interpreted inside,
// a quote is doubled, and line breaks (which would end the command) become
// spaces.
std::string gnuplot_quote(std::string_view s) {
    std::string out = "'";
    for (const char c : s) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '\'')
            out += "''";
        else if (u < 0x20 || u == 0x7F)
            out += ' ';
        else
            out += c;
    }
    out += '\'';
    return out;
}

bool is_executable(const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

fs::path find_gnuplot() {
    const fs::path standard = "/usr/bin/gnuplot";
    if (is_executable(standard)) return standard;
    const char* env = std::getenv("PATH");
    if (env == nullptr) return {};
    std::string_view rest = env;
    while (!rest.empty()) {
        const std::size_t colon = rest.find(':');
        const std::string_view dir = rest.substr(0, colon);
        rest = colon == std::string_view::npos ? std::string_view{} : rest.substr(colon + 1);
        if (dir.empty()) continue;
        const fs::path candidate = fs::path(dir) / "gnuplot";
        if (is_executable(candidate)) return candidate;
    }
    return {};
}

std::string read_text(const fs::path& p, std::size_t limit) {
    std::ifstream in(p, std::ios::binary);
    std::string s;
    if (!in) return s;
    s.resize(limit);
    in.read(s.data(), static_cast<std::streamsize>(limit));
    s.resize(static_cast<std::size_t>(in.gcount()));
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
    return s;
}

// Runs `exe script` with stdin from /dev/null and stdout+stderr into `log`.
// Returns an empty string on exit status 0, otherwise a description.
std::string run_gnuplot(const fs::path& exe, const fs::path& script, const fs::path& log) {
    posix_spawn_file_actions_t actions;
    if (posix_spawn_file_actions_init(&actions) != 0) return "cannot prepare to start gnuplot";
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::string arg0 = exe.string(), arg1 = script.string();
    std::array<char*, 3> argv = {arg0.data(), arg1.data(), nullptr};
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, arg0.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) return "cannot start " + arg0 + ": " + std::strerror(rc);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR)
            return std::string("waiting for gnuplot failed: ") + std::strerror(errno);
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {};
    std::string what = WIFEXITED(status)
                           ? "gnuplot exited with status " + std::to_string(WEXITSTATUS(status))
                           : "gnuplot was killed by signal " + std::to_string(WTERMSIG(status));
    const std::string output = read_text(log, 4000);
    if (!output.empty()) what += ": " + output;
    return what;
}

}  // namespace

bool plot_time_series_png(const fs::path& csv, const fs::path& png, const std::string& title,
                          const std::string& x_column, const std::vector<std::string>& y_columns,
                          const std::string& y_label, std::string* error, const fs::path& gnuplot,
                          const std::vector<std::string>& x_each, const std::string& x_label) {
    auto fail = [&](std::string message) {
        if (error != nullptr) *error = std::move(message);
        return false;
    };
    const fs::path out_tmp = with_suffix(png, ".tmp");
    const fs::path script = with_suffix(png, ".tmp.gp");
    const fs::path log = with_suffix(png, ".tmp.log");
    try {
        if (y_columns.empty()) return fail("plot " + png.string() + ": no columns to plot");

        // Resolve the names against the header ourselves: a clear error for a
        // misspelt column, and gnuplot then only sees column numbers.
        std::ifstream in(csv);
        std::string header;
        if (!in || !std::getline(in, header))
            return fail("plot " + png.string() + ": cannot read the header of " + csv.string());
        if (!header.empty() && header.back() == '\r') header.pop_back();
        std::vector<std::string> names;
        {
            std::stringstream ss(header);
            std::string name;
            while (std::getline(ss, name, ',')) names.push_back(name);
        }
        auto column_of = [&](const std::string& name) -> long {
            for (std::size_t k = 0; k < names.size(); ++k)
                if (names[k] == name) return static_cast<long>(k + 1);
            return -1;
        };
        const long xcol = column_of(x_column);
        if (xcol < 0)
            return fail("plot " + png.string() + ": column \"" + x_column + "\" is not in " +
                        csv.string());
        if (!x_each.empty() && x_each.size() != y_columns.size())
            return fail("plot " + png.string() + ": one x column per y column is needed");
        std::vector<long> xcols(y_columns.size(), xcol);
        for (std::size_t k = 0; k < x_each.size(); ++k) {
            xcols[k] = column_of(x_each[k]);
            if (xcols[k] < 0)
                return fail("plot " + png.string() + ": column \"" + x_each[k] + "\" is not in " +
                            csv.string());
        }
        std::vector<long> ycols;
        for (const std::string& y : y_columns) {
            const long c = column_of(y);
            if (c < 0)
                return fail("plot " + png.string() + ": column \"" + y + "\" is not in " +
                            csv.string());
            ycols.push_back(c);
        }

        const fs::path exe = gnuplot.empty() ? find_gnuplot() : gnuplot;
        if (exe.empty() || !is_executable(exe))
            return fail(gnuplot.empty()
                            ? std::string("gnuplot not found (looked for /usr/bin/gnuplot and on "
                                          "PATH)")
                            : "gnuplot not found at " + gnuplot.string());

        std::string s;
        s += "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n";
        s += "    set terminal pngcairo size 1000,600 noenhanced\n";
        s += "} else {\n";
        s += "    set terminal png size 1000,600 noenhanced\n";
        s += "}\n";
        s += "set output " + gnuplot_quote(out_tmp.string()) + "\n";
        s += "set datafile separator ','\n";
        s += "set title " + gnuplot_quote(title) + "\n";
        s += "set xlabel " + gnuplot_quote(x_label.empty() ? x_column : x_label) + "\n";
        s += "set ylabel " + gnuplot_quote(y_label) + "\n";
        s += "set grid\n";
        s += "set key below\n";
        s += "plot ";
        for (std::size_t k = 0; k < ycols.size(); ++k) {
            if (k > 0) s += ", \\\n     ";
            s += k == 0 ? gnuplot_quote(csv.string()) : std::string("''");
            s += " using " + std::to_string(xcols[k]) + ":" + std::to_string(ycols[k]);
            s += " skip 1 with lines linewidth 2 title " + gnuplot_quote(y_columns[k]);
        }
        s += "\nunset output\n";

        write_file_atomically(script, s);
        const std::string failure = run_gnuplot(exe, script, log);
        remove_quietly(script);
        remove_quietly(log);
        if (!failure.empty()) {
            remove_quietly(out_tmp);
            return fail("plot " + png.string() + ": " + failure);
        }
        std::error_code ec;
        const auto size = fs::file_size(out_tmp, ec);
        if (ec || size == 0) {
            remove_quietly(out_tmp);
            return fail("plot " + png.string() + ": gnuplot wrote no image");
        }
        rename_into_place(out_tmp, png);
    } catch (const std::exception& e) {
        remove_quietly(script);
        remove_quietly(log);
        remove_quietly(out_tmp);
        return fail("plot " + png.string() + ": " + e.what());
    }
    if (error != nullptr) error->clear();
    return true;
}

}  // namespace grist::output
