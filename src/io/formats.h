// File formats for particle data: CSV frames, VTK XML PolyData (.vtp), ParaView series (.pvd) and the
// per-frame stats table. These build the file contents in memory; output.h writes them to disk.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "simulation.h"

namespace rivulet {

/// A view of one instant of the fluid (pointers are not owned). Velocities, densities, pressures and
/// ids may be null (boundary files carry positions only).
struct FrameData {
    int dimension = 2;                   ///< 2 or 3.
    size_t count = 0;                    ///< Particles.
    double time = 0.0;                   ///< Simulated time (s).
    const float* positions = nullptr;    ///< count * dimension (m).
    const float* velocities = nullptr;   ///< count * dimension (m/s).
    const float* densities = nullptr;    ///< count (kg/m^3).
    const float* pressures = nullptr;    ///< count (Pa).
    const uint32_t* ids = nullptr;       ///< count stable ids.
};

/// The fluid of `sim` as it is now.
FrameData fluid_frame(const Simulation& sim);
/// The boundary (wall and obstacle) particles of `sim`: positions only.
FrameData boundary_frame(const Simulation& sim);

/// Time as written in stats.csv and frames.pvd, so that the two match exactly ("0.0200001").
std::string time_text(double t);

/// CSV text: header x,y,vx,vy,density,pressure (2D) or x,y,z,vx,vy,vz,density,pressure (3D), one row per
/// particle; with null velocities only the coordinates.
std::string csv_frame(const FrameData& frame);

/// VTK XML PolyData: Points (z = 0 in 2D), one vertex cell per particle, and the point data present in
/// `frame` (density, pressure, velocity with 3 components, id), as raw little-endian appended data; the
/// simulated time as field data TimeValue.
std::string vtp_frame(const FrameData& frame);

/// A parallel VTK PolyData file (.pvtp) over the pieces (.vtp files relative to it) of one frame, declaring
/// the point data that vtp_frame writes for `frame` (only which arrays it has is read from it).
std::string pvtp_frame(const FrameData& frame, const std::vector<std::string>& pieces);

/// A ParaView series file (.pvd) listing frame files and their simulated times.
class PvdSeries {
public:
    /// Adds `file` (relative to the .pvd) at simulated time `time` (s).
    void add(const std::string& file, double time);
    /// The .pvd text.
    std::string text() const;
    /// The entries so far: file and simulated time (s).
    const std::vector<std::pair<std::string, double>>& entries() const { return entries_; }
    /// Replaces the entries (to continue a series from a checkpoint).
    void restore(std::vector<std::pair<std::string, double>> entries) { entries_ = std::move(entries); }

private:
    std::vector<std::pair<std::string, double>> entries_;
};

/// Rows of a CSV table kept as text, header apart; the tables below add their rows to it.
class CsvRows {
public:
    /// Rows written so far.
    size_t rows() const { return rows_; }
    /// The rows so far, without the header.
    const std::string& body() const { return body_; }
    /// Replaces the rows (to continue a table from a checkpoint).
    void restore(std::string body, size_t rows) {
        body_ = std::move(body);
        rows_ = rows;
    }

protected:
    std::string body_;
    size_t rows_ = 0;
};

/// The stats table: one row per frame.
class StatsTable : public CsvRows {
public:
    /// Column names, comma separated.
    static const char* header();
    /// Adds a row; `solver_iterations` and `divergence_iterations` are averages per step since the last row.
    void add(const Stats& stats, double solver_iterations, double divergence_iterations);
    /// The CSV text with the header line.
    std::string text() const;
};

/// The probes table: time, then one column per probe (Pa or m), one row per frame.
class ProbeTable : public CsvRows {
public:
    /// A table with one column per probe of `probes`, named as they are.
    explicit ProbeTable(const std::vector<ProbeDef>& probes);
    /// Adds a row at simulated time `time` (s); `values` has one entry per probe.
    void add(double time, const std::vector<double>& values);
    /// The CSV text with the header line.
    std::string text() const;

private:
    std::string header_;
};

}  // namespace rivulet
