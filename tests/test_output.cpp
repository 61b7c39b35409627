// Tests for the output writers: the .vtp appended raw block decodes back to
// the exact particle data, collections and CSVs round-trip, JSON escapes, the
// atomic writes leave no temporary files, and the gnuplot plot yields a PNG.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "output.hpp"
#include "particles.hpp"

namespace fs = std::filesystem;
using namespace grist;

namespace {

class OutputTest : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               ("grist_test_output_" + std::to_string(::getpid()) + "_" + info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }

    // Any file in the test folder whose name contains ".tmp".
    std::vector<std::string> leftovers() const {
        std::vector<std::string> found;
        for (const auto& e : fs::directory_iterator(dir_))
            if (e.path().filename().string().find(".tmp") != std::string::npos)
                found.push_back(e.path().filename().string());
        return found;
    }

    fs::path dir_;
};

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cur;
    for (const char c : s) {
        if (c == sep) {
            out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

std::vector<std::string> lines_of(const std::string& s) {
    std::vector<std::string> out = split(s, '\n');
    if (!out.empty() && out.back().empty()) out.pop_back();
    return out;
}

double parse_double(const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    EXPECT_EQ(*end, '\0') << "not a number: " << s;
    return v;
}

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

ParticleStore sample_store() {
    ParticleStore p;
    const std::vector<Vec3> x = {{0.1, 0.2, 0.3},
                                 {1.0 / 3.0, -2.0 / 7.0, 1e-300},
                                 {-1.5e10, std::numbers::pi, -0.0},
                                 {4.9e-324, 1.7976931348623157e308, 123456789.123456789},
                                 {0.0, 0.0, 0.0}};
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double d = static_cast<double>(i);
        p.add_sphere(1000 + 7 * i, x[i], {d, -d, 0.5 * d}, {0.25 * d, 1.0 / (d + 3.0), -d},
                     0.001 * (d + 1.0) / 3.0, static_cast<std::uint16_t>(i % 3), 2500.0);
        p.force[i] = {1e-6 * d, 9.81 * d, -d / 7.0};
    }
    p.id.back() = std::numeric_limits<std::uint64_t>::max();
    return p;
}

// Minimal reader for the .vtp layout the writer produces.
struct VtpFile {
    std::string text;
    std::size_t data_start = 0;  // byte after the '_' marker

    explicit VtpFile(std::string t) : text(std::move(t)) {
        const std::string marker = "<AppendedData encoding=\"raw\">";
        const std::size_t a = text.find(marker);
        if (a == std::string::npos) throw std::runtime_error("no AppendedData");
        const std::size_t u = text.find('_', a + marker.size());
        if (u == std::string::npos) throw std::runtime_error("no '_' marker");
        data_start = u + 1;
    }

    // The XML before the binary block.
    std::string xml() const { return text.substr(0, data_start); }

    std::string attribute_in_tag(const std::string& tag_fragment, const std::string& attr) const {
        const std::string head = xml();
        const std::size_t at = head.find(tag_fragment);
        if (at == std::string::npos) throw std::runtime_error("no tag with " + tag_fragment);
        const std::size_t tag_start = head.rfind('<', at);
        const std::size_t tag_end = head.find('>', at);
        const std::string tag = head.substr(tag_start, tag_end - tag_start);
        const std::string key = " " + attr + "=\"";
        const std::size_t k = tag.find(key);
        if (k == std::string::npos) throw std::runtime_error("no " + attr + " in " + tag);
        const std::size_t v = k + key.size();
        return tag.substr(v, tag.find('"', v) - v);
    }

    template <class T>
    std::vector<T> array(const std::string& name) const {
        const std::uint64_t offset =
            std::stoull(attribute_in_tag("Name=\"" + name + "\"", "offset"));
        std::uint64_t bytes = 0;
        const std::size_t at = data_start + offset;
        if (at + sizeof bytes > text.size()) throw std::runtime_error("offset past end");
        std::memcpy(&bytes, text.data() + at, sizeof bytes);
        if (bytes % sizeof(T) != 0 || at + sizeof bytes + bytes > text.size())
            throw std::runtime_error("bad byte count for " + name);
        std::vector<T> out(bytes / sizeof(T));
        if (bytes > 0) std::memcpy(out.data(), text.data() + at + sizeof bytes, bytes);
        return out;
    }
};

std::vector<double> flatten(const std::vector<Vec3>& v) {
    std::vector<double> out;
    for (const Vec3& a : v) out.insert(out.end(), {a.x, a.y, a.z});
    return out;
}

void expect_same_doubles(const std::vector<double>& got, const std::vector<double>& want,
                         const std::string& what) {
    ASSERT_EQ(got.size(), want.size()) << what;
    for (std::size_t k = 0; k < got.size(); ++k)
        EXPECT_TRUE(same_bits(got[k], want[k]))
            << what << "[" << k << "]: " << got[k] << " vs " << want[k];
}

}  // namespace

// ------------------------------------------------------------ atomic writes

TEST_F(OutputTest, WriteFileAtomicallyReplacesExistingFileAndLeavesNoTmp) {
    const fs::path f = dir_ / "a.txt";
    output::write_file_atomically(f, "first version, rather long\n");
    EXPECT_EQ(slurp(f), "first version, rather long\n");
    output::write_file_atomically(f, std::string_view("second\0x", 8));
    EXPECT_EQ(slurp(f), std::string("second\0x", 8));
    output::write_file_atomically(f, [](std::ostream& os) { os << "third " << 3; });
    EXPECT_EQ(slurp(f), "third 3");
    EXPECT_TRUE(leftovers().empty());
}

TEST_F(OutputTest, WriteFileAtomicallyReportsThePathOnFailure) {
    const fs::path f = dir_ / "missing_folder" / "a.txt";
    try {
        output::write_file_atomically(f, "x");
        FAIL() << "expected std::runtime_error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
    }
    // The target is a directory: the rename fails, the temporary is removed.
    const fs::path d = dir_ / "is_a_dir";
    fs::create_directories(d / "child");
    EXPECT_THROW(output::write_file_atomically(d, "x"), std::runtime_error);
    EXPECT_TRUE(fs::is_directory(d));
    EXPECT_TRUE(leftovers().empty());
}

TEST_F(OutputTest, ThrowingCallbackKeepsTheOldFile) {
    const fs::path f = dir_ / "keep.txt";
    output::write_file_atomically(f, "old");
    EXPECT_THROW(output::write_file_atomically(f,
                                               [](std::ostream& os) {
                                                   os << "partial";
                                                   throw std::logic_error("boom");
                                               }),
                 std::logic_error);
    EXPECT_EQ(slurp(f), "old");
    EXPECT_TRUE(leftovers().empty());
}

TEST(OutputFormat, NumbersUseSeventeenSignificantDigitsAndRoundTrip) {
    EXPECT_EQ(output::format_number(0.1), "0.10000000000000001");
    EXPECT_EQ(output::format_number(1.0), "1");
    EXPECT_EQ(output::format_number(1e21), "1e+21");
    // Same text as printf("%.17g") (the test runs in the C locale).
    for (const double v : {-2.5e-300, 123456.789, 1e-5, 6.02214076e23, 0.3}) {
        std::array<char, 40> buf{};
        std::snprintf(buf.data(), buf.size(), "%.17g", v);
        EXPECT_EQ(output::format_number(v), buf.data());
    }
    for (const double v : {1.0 / 3.0, std::numbers::pi, 4.9e-324, 1.7976931348623157e308, -0.0})
        EXPECT_TRUE(same_bits(std::strtod(output::format_number(v).c_str(), nullptr), v)) << v;
}

// ------------------------------------------------------------ VTP

TEST_F(OutputTest, VtpHeaderAndAppendedBlockDecodeExactly) {
    const ParticleStore p = sample_store();
    const fs::path f = dir_ / "frame.vtp";
    const double time = 0.1 + 0.2;
    output::write_particles_vtp(f, p, time);
    EXPECT_TRUE(leftovers().empty());

    const VtpFile vtp(slurp(f));
    EXPECT_EQ(vtp.text.rfind("<?xml", 0), 0u);
    EXPECT_NE(vtp.xml().find("<VTKFile type=\"PolyData\""), std::string::npos);
    EXPECT_EQ(vtp.attribute_in_tag("<VTKFile", "header_type"), "UInt64");
    EXPECT_EQ(vtp.attribute_in_tag("<Piece", "NumberOfPoints"), std::to_string(p.size()));
    EXPECT_EQ(vtp.attribute_in_tag("<Piece", "NumberOfVerts"), std::to_string(p.size()));
    EXPECT_EQ(vtp.attribute_in_tag("Name=\"Points\"", "type"), "Float64");
    EXPECT_EQ(vtp.attribute_in_tag("Name=\"Points\"", "NumberOfComponents"), "3");
    EXPECT_EQ(vtp.attribute_in_tag("Name=\"velocity\"", "NumberOfComponents"), "3");
    EXPECT_EQ(vtp.attribute_in_tag("Name=\"id\"", "type"), "UInt64");
    EXPECT_EQ(vtp.attribute_in_tag("Name=\"material\"", "type"), "UInt16");
    EXPECT_NE(vtp.text.find("</AppendedData>\n</VTKFile>\n"), std::string::npos);
    EXPECT_EQ(vtp.text.size() - vtp.text.rfind("\n  </AppendedData>"),
              std::string("\n  </AppendedData>\n</VTKFile>\n").size());

    // FieldData time, exactly.
    for (const std::string name : {"TIME", "TimeValue"}) {
        const std::string tag = "Name=\"" + name + "\"";
        const std::size_t at = vtp.xml().find(tag);
        ASSERT_NE(at, std::string::npos) << name;
        const std::size_t open = vtp.xml().find('>', at) + 1;
        const std::string value = vtp.xml().substr(open, vtp.xml().find('<', open) - open);
        EXPECT_TRUE(same_bits(parse_double(value), time)) << value;
    }

    expect_same_doubles(vtp.array<double>("Points"), flatten(p.position), "Points");
    expect_same_doubles(vtp.array<double>("velocity"), flatten(p.velocity), "velocity");
    expect_same_doubles(vtp.array<double>("angular_velocity"), flatten(p.angular_velocity),
                        "angular_velocity");
    expect_same_doubles(vtp.array<double>("force"), flatten(p.force), "force");
    expect_same_doubles(vtp.array<double>("radius"), p.radius, "radius");
    EXPECT_EQ(vtp.array<std::uint64_t>("id"), p.id);
    EXPECT_EQ(vtp.array<std::uint16_t>("material"), p.material);
    std::vector<std::int64_t> conn, offs;
    for (std::size_t i = 0; i < p.size(); ++i) {
        conn.push_back(static_cast<std::int64_t>(i));
        offs.push_back(static_cast<std::int64_t>(i) + 1);
    }
    EXPECT_EQ(vtp.array<std::int64_t>("connectivity"), conn);
    EXPECT_EQ(vtp.array<std::int64_t>("offsets"), offs);
}

TEST_F(OutputTest, VtpHandlesManyParticlesAndAnEmptyStore) {
    ParticleStore big;
    const std::size_t n = 10007;  // more than one connectivity chunk
    for (std::size_t i = 0; i < n; ++i) {
        const double d = static_cast<double>(i);
        big.add_sphere(i, {d, 0.5 * d, -d}, {}, {}, 0.01, 0, 1000.0);
    }
    output::write_particles_vtp(dir_ / "big.vtp", big, 1.0);
    const VtpFile vtp(slurp(dir_ / "big.vtp"));
    EXPECT_EQ(vtp.attribute_in_tag("<Piece", "NumberOfPoints"), std::to_string(n));
    expect_same_doubles(vtp.array<double>("Points"), flatten(big.position), "Points");
    const auto offs = vtp.array<std::int64_t>("offsets");
    ASSERT_EQ(offs.size(), n);
    EXPECT_EQ(offs.front(), 1);
    EXPECT_EQ(offs.back(), static_cast<std::int64_t>(n));

    output::write_particles_vtp(dir_ / "empty.vtp", ParticleStore{}, 0.0);
    const VtpFile empty(slurp(dir_ / "empty.vtp"));
    EXPECT_EQ(empty.attribute_in_tag("<Piece", "NumberOfPoints"), "0");
    EXPECT_TRUE(empty.array<double>("Points").empty());
    EXPECT_TRUE(empty.array<std::int64_t>("connectivity").empty());
    EXPECT_TRUE(leftovers().empty());
}

TEST_F(OutputTest, VtpRejectsAnInconsistentStore) {
    ParticleStore p = sample_store();
    p.force.pop_back();
    EXPECT_THROW(output::write_particles_vtp(dir_ / "bad.vtp", p, 0.0), std::invalid_argument);
    EXPECT_FALSE(fs::exists(dir_ / "bad.vtp"));
}

// ------------------------------------------------------------ PVD

TEST_F(OutputTest, PvdListsFramesInOrderAfterEveryAdd) {
    const fs::path f = dir_ / "particles.pvd";
    output::PvdSeries pvd(f);
    const std::vector<double> times = {0.0, 0.1, 1.0 / 3.0};
    const std::vector<std::string> files = {"frames/p_0.vtp", "frames/p_1.vtp",
                                            "frames/a&b \"q\".vtp"};
    for (std::size_t k = 0; k < times.size(); ++k) {
        pvd.add(times[k], files[k]);
        EXPECT_TRUE(leftovers().empty());
        const std::string text = slurp(f);
        EXPECT_EQ(text.rfind("<?xml", 0), 0u);
        EXPECT_NE(text.find("<VTKFile type=\"Collection\""), std::string::npos);
        EXPECT_NE(text.find("</Collection>\n</VTKFile>"), std::string::npos);
        // Every frame so far, in order, with exact times.
        std::size_t pos = 0, seen = 0;
        while ((pos = text.find("<DataSet ", pos)) != std::string::npos) {
            const std::size_t end = text.find("/>", pos);
            const std::string tag = text.substr(pos, end - pos);
            const auto attr = [&](const std::string& name) {
                const std::size_t v = tag.find(" " + name + "=\"") + name.size() + 3;
                return tag.substr(v, tag.find('"', v) - v);
            };
            ASSERT_LT(seen, times.size());
            EXPECT_TRUE(same_bits(parse_double(attr("timestep")), times[seen]));
            const std::string expect_file =
                seen == 2 ? "frames/a&amp;b &quot;q&quot;.vtp" : files[seen];
            EXPECT_EQ(attr("file"), expect_file);
            ++seen;
            pos = end;
        }
        EXPECT_EQ(seen, k + 1);
    }
    EXPECT_EQ(pvd.frames().size(), 3u);
}

// ------------------------------------------------------------ CSV

TEST_F(OutputTest, TimeSeriesCsvRoundTripsExactly) {
    const fs::path f = dir_ / "series.csv";
    output::TimeSeriesCsv csv(f, {"time", "kinetic_energy", "mass"});
    const std::vector<std::vector<double>> rows = {
        {0.0, 0.1, 1.0 / 3.0},
        {1e-310, -0.0, std::numbers::pi},
        {1.7976931348623157e308, -2.2250738585072014e-308, 123456789012345678.0}};
    csv.add_row(rows[0]);
    csv.flush();
    EXPECT_EQ(lines_of(slurp(f)).size(), 2u);
    csv.add_row(rows[1]);
    csv.add_row(rows[2]);
    csv.flush();
    csv.flush();  // rewrites, never appends
    EXPECT_TRUE(leftovers().empty());
    EXPECT_EQ(csv.row_count(), 3u);

    const auto lines = lines_of(slurp(f));
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_EQ(lines[0], "time,kinetic_energy,mass");
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const auto fields = split(lines[r + 1], ',');
        ASSERT_EQ(fields.size(), 3u);
        for (std::size_t c = 0; c < 3; ++c)
            EXPECT_TRUE(same_bits(parse_double(fields[c]), rows[r][c])) << lines[r + 1];
    }
}

TEST_F(OutputTest, TimeSeriesCsvRejectsWrongRowsAndBadColumns) {
    output::TimeSeriesCsv csv(dir_ / "s.csv", {"a", "b"});
    EXPECT_THROW(csv.add_row({1.0}), std::invalid_argument);
    EXPECT_THROW(csv.add_row({1.0, 2.0, 3.0}), std::invalid_argument);
    EXPECT_EQ(csv.row_count(), 0u);
    csv.add_row({1.0, 2.0});
    csv.flush();
    EXPECT_EQ(slurp(dir_ / "s.csv"), "a,b\n1,2\n");
    EXPECT_THROW(output::TimeSeriesCsv(dir_ / "t.csv", {"a,b"}), std::invalid_argument);
    EXPECT_THROW(output::TimeSeriesCsv(dir_ / "t.csv", {""}), std::invalid_argument);
    EXPECT_THROW(output::TimeSeriesCsv(dir_ / "t.csv", {}), std::invalid_argument);
}

TEST_F(OutputTest, ParticleCsvHasTheLoaderHeaderAndExactValues) {
    const ParticleStore p = sample_store();
    const fs::path f = dir_ / "packing.csv";
    output::write_particles_csv(f, p, {"glass", "steel", "sand"});
    EXPECT_TRUE(leftovers().empty());
    const auto lines = lines_of(slurp(f));
    ASSERT_EQ(lines.size(), p.size() + 1);
    EXPECT_EQ(lines[0], "x,y,z,radius,material,vx,vy,vz");
    const std::vector<std::string> names = {"glass", "steel", "sand"};
    for (std::size_t i = 0; i < p.size(); ++i) {
        const auto fields = split(lines[i + 1], ',');
        ASSERT_EQ(fields.size(), 8u) << lines[i + 1];
        const std::vector<double> want = {p.position[i].x, p.position[i].y, p.position[i].z,
                                          p.radius[i],     p.velocity[i].x, p.velocity[i].y,
                                          p.velocity[i].z};
        const std::vector<std::size_t> numeric = {0, 1, 2, 3, 5, 6, 7};
        for (std::size_t k = 0; k < numeric.size(); ++k)
            EXPECT_TRUE(same_bits(parse_double(fields[numeric[k]]), want[k])) << lines[i + 1];
        EXPECT_EQ(fields[4], names[p.material[i]]);
    }
}

TEST_F(OutputTest, ParticleCsvRejectsUnnamedMaterials) {
    const ParticleStore p = sample_store();  // uses materials 0..2
    EXPECT_THROW(output::write_particles_csv(dir_ / "p.csv", p, {"glass", "steel"}),
                 std::out_of_range);
    EXPECT_THROW(output::write_particles_csv(dir_ / "p.csv", p, {"glass", "st,eel", "sand"}),
                 std::invalid_argument);
    EXPECT_FALSE(fs::exists(dir_ / "p.csv"));
}

// ------------------------------------------------------------ JSON

TEST(OutputJson, EscapesStringsAndWritesNullForNonFinite) {
    output::JsonObject j;
    j.set("text", std::string("say \"hi\"\\ then\nnew line\ttab\x01 \xc3\xa9"));
    j.set("nan", std::numeric_limits<double>::quiet_NaN());
    j.set("inf", -std::numeric_limits<double>::infinity());
    j.set("tenth", 0.1);
    j.set("key \"q\"", true);
    const std::string s = j.dump();
    EXPECT_NE(s.find(R"("text": "say \"hi\"\\ then\nnew line\ttab\u0001 )"
                     "\xc3\xa9\""),
              std::string::npos)
        << s;
    EXPECT_NE(s.find("\"nan\": null"), std::string::npos) << s;
    EXPECT_NE(s.find("\"inf\": null"), std::string::npos) << s;
    EXPECT_NE(s.find("\"tenth\": 0.10000000000000001"), std::string::npos) << s;
    EXPECT_NE(s.find(R"("key \"q\"": true)"), std::string::npos) << s;
    // No raw control characters other than the layout newlines.
    for (const char c : s)
        EXPECT_TRUE(static_cast<unsigned char>(c) >= 0x20 || c == '\n') << static_cast<int>(c);
}

TEST(OutputJson, KeepsInsertionOrderNestsAndTypesIntegers) {
    output::JsonObject inner;
    inner.set("count", 3);
    inner.set("name", "bed");
    output::JsonObject j;
    j.set("zeta", false);
    j.set("alpha", std::numeric_limits<std::uint64_t>::max());
    j.set("beta", std::numeric_limits<std::int64_t>::min());
    j.set("inner", inner);
    j.set("empty", output::JsonObject{});
    j.set("list", std::vector<double>{1.5, std::nan(""), -2.0});
    j.set("alpha", std::size_t{7});  // replaced in place
    EXPECT_EQ(j.dump(),
              "{\n"
              "  \"zeta\": false,\n"
              "  \"alpha\": 7,\n"
              "  \"beta\": -9223372036854775808,\n"
              "  \"inner\": {\n"
              "    \"count\": 3,\n"
              "    \"name\": \"bed\"\n"
              "  },\n"
              "  \"empty\": {},\n"
              "  \"list\": [1.5, null, -2]\n"
              "}");
    EXPECT_TRUE(j.contains("inner"));
    EXPECT_FALSE(j.contains("count"));
    EXPECT_EQ(output::JsonObject{}.dump(), "{}");
}

TEST_F(OutputTest, WriteJsonIsAtomicAndEndsWithNewline) {
    output::JsonObject j;
    j.set("steps", std::uint64_t{12});
    output::write_json(dir_ / "summary.json", j);
    EXPECT_EQ(slurp(dir_ / "summary.json"), "{\n  \"steps\": 12\n}\n");
    EXPECT_TRUE(leftovers().empty());
}

// ------------------------------------------------------------ plot

TEST_F(OutputTest, PlotProducesAPng) {
    if (::access("/usr/bin/gnuplot", X_OK) != 0) GTEST_SKIP() << "/usr/bin/gnuplot not installed";
    output::TimeSeriesCsv csv(dir_ / "series.csv", {"time", "kinetic_energy", "potential"});
    for (int k = 0; k < 50; ++k) {
        const double t = 0.01 * k;
        csv.add_row({t, std::exp(-t), t * t});
    }
    csv.flush();
    std::string error = "stale";
    // Quotes, backslashes, a newline and enhanced-text markup in user strings.
    const bool ok = output::plot_time_series_png(
        dir_ / "series.csv", dir_ / "series.png", "it's a \"test\"\n_{x}^2 @ \\n", "time",
        {"kinetic_energy", "potential"}, "energy (J) 'quoted'", &error);
    ASSERT_TRUE(ok) << error;
    EXPECT_TRUE(error.empty());
    const std::string png = slurp(dir_ / "series.png");
    ASSERT_GT(png.size(), 8u);
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_TRUE(leftovers().empty());
}

// One x column per y column (two presses, each force against its own
// position): a PNG is written; a list of the wrong length or an unknown x
// column is refused by name, leaving no file behind.
TEST_F(OutputTest, PlotWithOneXColumnPerY) {
    if (::access("/usr/bin/gnuplot", X_OK) != 0) GTEST_SKIP() << "/usr/bin/gnuplot not installed";
    output::TimeSeriesCsv csv(dir_ / "walls.csv", {"time", "a_z", "a_fz", "b_z", "b_fz"});
    for (int k = 0; k < 20; ++k)
        csv.add_row({0.01 * k, 0.1 - 0.001 * k, 2.0 * k, 0.1 - 0.002 * k, 1.0 * k});
    csv.flush();
    std::string error;
    ASSERT_TRUE(output::plot_time_series_png(dir_ / "walls.csv", dir_ / "p.png", "t", "a_z",
                                             {"a_fz", "b_fz"}, "N", &error, {}, {"a_z", "b_z"},
                                             "z (m)"))
        << error;
    EXPECT_EQ(slurp(dir_ / "p.png").substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_FALSE(output::plot_time_series_png(dir_ / "walls.csv", dir_ / "q.png", "t", "a_z",
                                              {"a_fz", "b_fz"}, "N", &error, {}, {"a_z"}));
    EXPECT_NE(error.find("one x column per y column"), std::string::npos) << error;
    EXPECT_FALSE(output::plot_time_series_png(dir_ / "walls.csv", dir_ / "q.png", "t", "a_z",
                                              {"a_fz", "b_fz"}, "N", &error, {}, {"a_z", "c_z"}));
    EXPECT_NE(error.find("\"c_z\""), std::string::npos) << error;
    EXPECT_FALSE(fs::exists(dir_ / "q.png"));
    EXPECT_TRUE(leftovers().empty());
}

TEST_F(OutputTest, PlotFailsCleanlyWithoutCrashing) {
    output::TimeSeriesCsv csv(dir_ / "s.csv", {"time", "y"});
    csv.add_row({0.0, 1.0});
    csv.add_row({1.0, 2.0});
    csv.flush();
    std::string error;
    EXPECT_FALSE(output::plot_time_series_png(dir_ / "s.csv", dir_ / "a.png", "t", "time", {"y"},
                                              "y", &error, dir_ / "no_such_gnuplot"));
    EXPECT_NE(error.find("gnuplot not found"), std::string::npos) << error;
    EXPECT_FALSE(output::plot_time_series_png(dir_ / "s.csv", dir_ / "a.png", "t", "time", {"nope"},
                                              "y", &error));
    EXPECT_NE(error.find("\"nope\""), std::string::npos) << error;
    EXPECT_FALSE(output::plot_time_series_png(dir_ / "missing.csv", dir_ / "a.png", "t", "time",
                                              {"y"}, "y", nullptr));
    EXPECT_FALSE(fs::exists(dir_ / "a.png"));
    EXPECT_TRUE(leftovers().empty());
}

TEST_F(OutputTest, PlotReportsGnuplotErrors) {
    if (::access("/usr/bin/gnuplot", X_OK) != 0) GTEST_SKIP() << "/usr/bin/gnuplot not installed";
    // A header and no data rows: gnuplot refuses to plot.
    output::TimeSeriesCsv csv(dir_ / "s.csv", {"time", "y"});
    csv.flush();
    std::string error;
    EXPECT_FALSE(output::plot_time_series_png(dir_ / "s.csv", dir_ / "a.png", "t", "time", {"y"},
                                              "y", &error));
    EXPECT_NE(error.find("gnuplot exited with status"), std::string::npos) << error;
    EXPECT_FALSE(fs::exists(dir_ / "a.png"));
    EXPECT_TRUE(leftovers().empty());
}
