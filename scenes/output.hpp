// Output writers for runs: ParaView particle frames (.vtp) and their .pvd
// collection, time-series and particle CSV files, small JSON summaries and
// gnuplot PNG plots. Every file is written to `<path>.tmp` and renamed over
// the target, so a run that is interrupted (or a reader polling the folder)
// never sees a half-written file: it sees the previous version or the new one.
// There is no fsync, so this protects against the process dying, not against
// the machine losing power.
#pragma once

#include <concepts>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "particles.hpp"

namespace grist::output {

// A double in the shortest form printf("%.17g") gives, which round-trips
// exactly through strtod. Locale-independent (always a '.' decimal point).
std::string format_number(double value);

// The opening of an ASCII VTK XML PolyData file shared by the geometry and
// bond frames: the header, field data TIME and TimeValue (= time), the
// Piece with `points` points and `cells` cells of `cell_kind` ("Polys" or
// "Lines"), up to and including the opening of the Points' data array.
std::string vtp_polydata_opening(double time, std::size_t points, const char* cell_kind,
                                 std::size_t cells);

// Writes `contents` to `path` through `path + ".tmp"` and a rename. Throws
// std::runtime_error naming the path when the file cannot be written or
// renamed; the temporary file is removed on failure and the old target, if
// any, is left untouched.
void write_file_atomically(const std::filesystem::path& path, std::string_view contents);

// The same, with the contents streamed by `write` into a buffered binary
// stream, for large files that should not be assembled in memory first. An
// exception thrown by `write` removes the temporary file and propagates.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write);

// ParaView particle frame: VTK XML PolyData with one vertex per particle.
// Points and PointData (id, radius, material, velocity, angular_velocity,
// force, and temperature when the store is thermal) are stored in one appended raw block
// (header_type UInt64, native byte order); FieldData holds the time as TIME (VisIt) and TimeValue
// (ParaView file series). Throws std::invalid_argument when the store's
// field arrays have different lengths, std::runtime_error on I/O failure.
void write_particles_vtp(const std::filesystem::path& file, const ParticleStore& p, double time);

// A ParaView collection (.pvd) of frames. Each add() rewrites the whole file
// atomically, so an interrupted run leaves a valid .pvd listing every frame
// added so far. Frame paths are written as given (relative to the .pvd's
// folder, as ParaView resolves them).
class PvdSeries {
  public:
    struct Frame {
        double time;
        std::string file;
        int part = 0;  // several files at one time: one part (block) each
    };

    explicit PvdSeries(std::filesystem::path pvd_file);

    void add(double time, const std::string& relative_file, int part = 0);

    const std::filesystem::path& path() const { return path_; }
    const std::vector<Frame>& frames() const { return frames_; }

  private:
    std::filesystem::path path_;
    std::vector<Frame> frames_;
};

// A CSV time series kept in memory; flush() rewrites the whole file
// atomically (header line of column names, then one row per add_row, numbers
// as format_number). The destructor does not flush. Column names must be
// non-empty and free of commas, quotes and line breaks (std::invalid_argument).
class TimeSeriesCsv {
  public:
    TimeSeriesCsv(std::filesystem::path file, std::vector<std::string> columns);

    // Throws std::invalid_argument unless values.size() == columns().size().
    void add_row(const std::vector<double>& values);
    void flush();

    const std::filesystem::path& path() const { return path_; }
    const std::vector<std::string>& columns() const { return columns_; }
    std::size_t row_count() const { return rows_; }

  private:
    std::filesystem::path path_;
    std::vector<std::string> columns_;
    std::string text_;  // header and rows, already formatted
    std::size_t rows_ = 0;
};

// Particle CSV with header exactly `x,y,z,radius,material,vx,vy,vz` (plus
// `,temperature` when the store is thermal), the
// material written as material_names[p.material[i]]: the particle-file format
// the scene loader reads, so a settled packing can seed another scene.
// Throws std::out_of_range for a material index without a name,
// std::invalid_argument for a name that would break the CSV (comma, quote,
// line break, empty) or inconsistent store arrays, std::runtime_error on I/O.
void write_particles_csv(const std::filesystem::path& file, const ParticleStore& p,
                         const std::vector<std::string>& material_names);

// A minimal JSON object writer. Keys keep their insertion order; setting an
// existing key replaces its value in place. Doubles are written with 17
// significant digits, non-finite doubles as null; strings are escaped
// (quotes, backslashes, control characters), other bytes pass through, so
// UTF-8 stays UTF-8.
class JsonObject {
  public:
    void set(std::string key, double value);
    void set(std::string key, bool value);
    void set(std::string key, std::string value);
    void set(std::string key, const char* value) { set(std::move(key), std::string(value)); }
    void set(std::string key, const JsonObject& value);
    void set(std::string key, const std::vector<double>& values);  // array of numbers
    // Any integer type except bool, written exactly (no round trip through double).
    template <std::integral T>
    requires(!std::same_as<T, bool>) void set(std::string key, T value) {
        if constexpr (std::is_signed_v<T>)
            set_signed(std::move(key), static_cast<std::int64_t>(value));
        else
            set_unsigned(std::move(key), static_cast<std::uint64_t>(value));
    }

    bool empty() const { return entries_.empty(); }
    bool contains(std::string_view key) const;

    // Pretty-printed with two-space indentation, no trailing newline.
    std::string dump() const;

  private:
    struct Entry {
        std::string key;
        std::string scalar;  // formatted value, unless child >= 0
        long child = -1;     // index into children_ for nested objects
    };

    void set_signed(std::string key, std::int64_t value);
    void set_unsigned(std::string key, std::uint64_t value);
    void put(std::string key, std::string scalar, long child);
    void dump_into(std::string& out, int indent) const;

    std::vector<Entry> entries_;
    std::vector<JsonObject> children_;
};

// Writes value.dump() plus a newline atomically.
void write_json(const std::filesystem::path& file, const JsonObject& value);

// Plots y_columns against x_column of a CSV (first line = column names, as
// TimeSeriesCsv writes) into a PNG with gnuplot: pngcairo 1000x600 when that
// terminal exists, otherwise png. The PNG is written as `png + ".tmp"` and
// renamed. Returns false and sets *error (if error is non-null) when gnuplot
// is missing or fails or a column is not in the header; never throws.
// `gnuplot` overrides the executable; empty means /usr/bin/gnuplot, else
// `gnuplot` on PATH. Strings reach gnuplot only as quoted literals in a
// script file (no shell, no enhanced-text markup).
bool plot_time_series_png(const std::filesystem::path& csv, const std::filesystem::path& png,
                          const std::string& title, const std::string& x_column,
                          const std::vector<std::string>& y_columns, const std::string& y_label,
                          std::string* error, const std::filesystem::path& gnuplot = {},
                          const std::vector<std::string>& x_each = {},
                          const std::string& x_label = {});
// x_each (optional, one per y column) draws y_columns[k] against x_each[k];
// x_label (optional) replaces x_column as the x axis label.

}  // namespace grist::output
