// An output directory of a run: scene.json (the effective scene), boundary.vtp/.csv, frame_NNNNN.vtp/.csv,
// frames.pvd, stats.csv, probes.csv when the scene has probes and, after a blow-up, last_good.vtp/.csv.
// Every file is written whole through a temporary name, and frames.pvd, stats.csv and probes.csv are
// rewritten after each frame, so the directory is consistent at every moment: frame k is the instant of
// stats row k, of probes row k and of the k-th entry of frames.pvd.
#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "io/formats.h"
#include "parallel/communicator.h"
#include "simulation.h"

namespace rivulet {

/// Frame file format of an output directory.
enum class FrameFormat {
    vtk,   ///< frame_NNNNN.vtp + frames.pvd + boundary.vtp.
    csv,   ///< frame_NNNNN.csv + boundary.csv.
    none,  ///< No frames; stats.csv and scene.json only.
};

/// Parses "vtk", "csv" or "none"; throws std::invalid_argument otherwise.
FrameFormat parse_frame_format(const std::string& name);

/// What an output directory's tables hold so far (OutputDir::progress), kept in a checkpoint to continue
/// them exactly where it was taken.
struct OutputProgress {
    size_t frames = 0;                                   ///< Numbered frames written.
    std::vector<std::pair<std::string, double>> series;  ///< frames.pvd's entries (file, time in s).
    std::string stats_rows;                              ///< stats.csv without its header.
    size_t stats_count = 0;                              ///< Its rows.
    std::string probe_rows;                              ///< probes.csv without its header ("" without probes).
    size_t probe_count = 0;                              ///< Its rows.
};

/// Writes one run's files into a directory.
class OutputDir {
public:
    /// Creates `dir` (with parents) if needed and checks that a file can be written there; removes frame
    /// files and the probes table of an earlier run (frame_*.vtp/.csv, last_good.*, probes.csv). Throws
    /// IoError naming the directory. With `comm` of several ranks the directory holds one data set of a
    /// distributed run: rank 0 writes the tables, CSV frames (gathered) and the .pvtp file of each VTK
    /// frame, whose pieces frame_NNNNN_pR.vtp each rank R writes; every call is then collective and an
    /// IoError on any rank is thrown on all of them with the same message.
    OutputDir(std::string dir, FrameFormat format, Communicator* comm = nullptr);
    /// Reopens `dir` to continue a run from a checkpoint: removes the frames from number progress.frames on
    /// and last_good.*, and rewrites frames.pvd, stats.csv and probes.csv (for a scene with `probes`) as
    /// `progress` has them, dropping what was written after the checkpoint (the pieces and .pvtp files of a
    /// distributed run's frames as well). Throws IoError naming the directory. With `comm` of several ranks
    /// rank 0 does this, every rank is given the same `progress`, and the failure is thrown on all of them.
    OutputDir(std::string dir, FrameFormat format, const OutputProgress& progress, const std::vector<ProbeDef>& probes,
              Communicator* comm = nullptr);
    /// The tables so far, for a checkpoint.
    OutputProgress progress() const;

    /// Writes scene.json.
    void write_scene(const std::string& scene_json);
    /// Writes the boundary particles once (boundary.vtp or boundary.csv).
    void write_boundary(const Simulation& sim);
    /// Writes the next frame, its stats row and its probes row (when the scene has probes);
    /// `solver_iterations` and `divergence_iterations` are the averages per step since the previous frame.
    /// Returns the stats row written.
    Stats write_frame(const Simulation& sim, double solver_iterations, double divergence_iterations);
    /// After a blow-up: writes the simulation's (last good) state as last_good.vtp/.csv, with its stats row
    /// and series entry. Returns the stats row written.
    Stats write_last_good(const Simulation& sim, double solver_iterations, double divergence_iterations);

    const std::string& dir() const { return dir_; }   ///< The directory.
    size_t frames_written() const { return frames_; } ///< Numbered frames written.

private:
    // Creates dir_ if needed and checks that a file can be written there.
    void open_dir();
    std::string path(const std::string& name) const;
    Stats write_state(const Simulation& sim, const std::string& stem, double solver_iterations,
                     double divergence_iterations);

    // The first rank's failure message of a collective write, thrown on every rank.
    void agree(const std::string& failure) const;

    std::string dir_;
    FrameFormat format_;
    Communicator* comm_ = nullptr;  // several ranks, else null
    PvdSeries series_;
    StatsTable stats_;
    std::unique_ptr<ProbeTable> probes_;  // made at the first frame of a scene with probes
    size_t frames_ = 0;
};

}  // namespace rivulet
