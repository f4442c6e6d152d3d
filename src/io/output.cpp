#include "io/output.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <regex>
#include <stdexcept>

#include "io/atomic_file.h"

namespace rivulet {

namespace fs = std::filesystem;

FrameFormat parse_frame_format(const std::string& name) {
    if (name == "vtk") return FrameFormat::vtk;
    if (name == "csv") return FrameFormat::csv;
    if (name == "none") return FrameFormat::none;
    throw std::invalid_argument("unknown frame format \"" + name + "\" (expected vtk, csv or none)");
}

OutputDir::OutputDir(std::string dir, FrameFormat format) : dir_(std::move(dir)), format_(format) {
    open_dir();
    std::error_code ec;
    static const std::regex stale(R"((frame_[0-9]+|last_good)\.(vtp|csv)|probes\.csv)");
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_, ec))
        if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), stale))
            fs::remove(entry.path(), ec);
}

OutputDir::OutputDir(std::string dir, FrameFormat format, const OutputProgress& progress,
                     const std::vector<ProbeDef>& probes)
    : dir_(std::move(dir)), format_(format), frames_(progress.frames) {
    open_dir();
    std::error_code ec;
    static const std::regex numbered(R"(frame_([0-9]+)\.(vtp|csv))"), last_good(R"(last_good\.(vtp|csv))");
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_, ec)) {
        if (!entry.is_regular_file()) continue;
        const std::string name = entry.path().filename().string();
        std::smatch m;
        const bool later = std::regex_match(name, m, numbered) && std::stoull(m[1].str()) >= progress.frames;
        if (later || std::regex_match(name, last_good)) fs::remove(entry.path(), ec);
    }
    series_.restore(progress.series);
    stats_.restore(progress.stats_rows, progress.stats_count);
    if (format_ == FrameFormat::vtk) write_file_atomic(path("frames.pvd"), series_.text());
    write_file_atomic(path("stats.csv"), stats_.text());
    if (!probes.empty()) {
        probes_ = std::make_unique<ProbeTable>(probes);
        probes_->restore(progress.probe_rows, progress.probe_count);
        write_file_atomic(path("probes.csv"), probes_->text());
    }
}

OutputProgress OutputDir::progress() const {
    OutputProgress p;
    p.frames = frames_;
    p.series = series_.entries();
    p.stats_rows = stats_.body();
    p.stats_count = stats_.rows();
    if (probes_) {
        p.probe_rows = probes_->body();
        p.probe_count = probes_->rows();
    }
    return p;
}

void OutputDir::open_dir() {
    std::error_code ec;
    if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec))
        throw IoError("output directory " + dir_ + " exists and is not a directory");
    fs::create_directories(dir_, ec);
    if (ec) throw IoError("cannot create output directory " + dir_ + ": " + ec.message());
    const std::string probe = path(".rivulet-write-test");
    std::FILE* f = std::fopen(probe.c_str(), "wb");
    if (!f) throw IoError("output directory " + dir_ + " is not writable: " + std::strerror(errno));
    std::fclose(f);
    std::remove(probe.c_str());
}

std::string OutputDir::path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

void OutputDir::write_scene(const std::string& scene_json) { write_file_atomic(path("scene.json"), scene_json); }

void OutputDir::write_boundary(const Simulation& sim) {
    if (format_ == FrameFormat::vtk) write_file_atomic(path("boundary.vtp"), vtp_frame(boundary_frame(sim)));
    if (format_ == FrameFormat::csv) write_file_atomic(path("boundary.csv"), csv_frame(boundary_frame(sim)));
}

Stats OutputDir::write_state(const Simulation& sim, const std::string& stem, double solver_iterations,
                            double divergence_iterations) {
    const FrameData frame = fluid_frame(sim);
    if (format_ == FrameFormat::vtk) {
        write_file_atomic(path(stem + ".vtp"), vtp_frame(frame));
        series_.add(stem + ".vtp", frame.time);
        write_file_atomic(path("frames.pvd"), series_.text());
    } else if (format_ == FrameFormat::csv) {
        write_file_atomic(path(stem + ".csv"), csv_frame(frame));
    }
    const Stats stats = sim.stats();
    stats_.add(stats, solver_iterations, divergence_iterations);
    write_file_atomic(path("stats.csv"), stats_.text());
    if (!sim.def().probes.empty()) {
        if (!probes_) probes_ = std::make_unique<ProbeTable>(sim.def().probes);
        probes_->add(stats.time, sim.probe_values());
        write_file_atomic(path("probes.csv"), probes_->text());
    }
    return stats;
}

Stats OutputDir::write_frame(const Simulation& sim, double solver_iterations, double divergence_iterations) {
    char stem[32];
    std::snprintf(stem, sizeof stem, "frame_%05zu", frames_);
    const Stats stats = write_state(sim, stem, solver_iterations, divergence_iterations);
    ++frames_;
    return stats;
}

Stats OutputDir::write_last_good(const Simulation& sim, double solver_iterations, double divergence_iterations) {
    return write_state(sim, "last_good", solver_iterations, divergence_iterations);
}

}  // namespace rivulet
