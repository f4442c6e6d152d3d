#include "io/output.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <regex>
#include <stdexcept>
#include <type_traits>

#include "io/atomic_file.h"

namespace rivulet {

namespace fs = std::filesystem;

FrameFormat parse_frame_format(const std::string& name) {
    if (name == "vtk") return FrameFormat::vtk;
    if (name == "csv") return FrameFormat::csv;
    if (name == "none") return FrameFormat::none;
    throw std::invalid_argument("unknown frame format \"" + name + "\" (expected vtk, csv or none)");
}

OutputDir::OutputDir(std::string dir, FrameFormat format, Communicator* comm)
    : dir_(std::move(dir)), format_(format), comm_(comm && comm->size() > 1 ? comm : nullptr) {
    std::string failure;
    if (!comm_ || comm_->rank() == 0) {
        try {
            open_dir();
        } catch (const IoError& e) {
            failure = e.what();
        }
        std::error_code ec;
        static const std::regex stale(R"((frame_[0-9]+|last_good)(_p[0-9]+)?\.(vtp|pvtp|csv)|probes\.csv)");
        if (failure.empty())
            for (const fs::directory_entry& entry : fs::directory_iterator(dir_, ec))
                if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), stale))
                    fs::remove(entry.path(), ec);
    }
    if (comm_) agree(failure);
    else if (!failure.empty()) throw IoError(failure);
}

void OutputDir::agree(const std::string& failure) const {
    const std::string first = first_message(*comm_, failure);
    if (!first.empty()) throw IoError(first);
}

namespace {

// One rank's fluid as bytes for gathering: count, then positions, velocities, densities, pressures, ids.
std::vector<char> frame_bytes(const Simulation& sim) {
    const size_t n = sim.fluid_count(), d = static_cast<size_t>(sim.dimension());
    std::vector<char> out;
    auto add = [&](const void* p, size_t bytes) {
        const char* c = static_cast<const char*>(p);
        out.insert(out.end(), c, c + bytes);
    };
    const uint64_t count = n;
    add(&count, sizeof count);
    add(sim.positions(), n * d * sizeof(float));
    add(sim.velocities(), n * d * sizeof(float));
    add(sim.densities(), n * sizeof(float));
    add(sim.pressures(), n * sizeof(float));
    add(sim.ids(), n * sizeof(uint32_t));
    return out;
}

// All ranks' fluid on rank 0 (from frame_bytes), in rank order.
struct GatheredFrame {
    std::vector<float> x, v, rho, p;
    std::vector<uint32_t> id;
    FrameData view(int dimension, double time) const {
        FrameData f;
        f.dimension = dimension;
        f.count = id.size();
        f.time = time;
        f.positions = x.data();
        f.velocities = v.data();
        f.densities = rho.data();
        f.pressures = p.data();
        f.ids = id.data();
        return f;
    }
};

GatheredFrame gathered(const std::vector<std::vector<char>>& parts, size_t d) {
    GatheredFrame g;
    for (const std::vector<char>& part : parts) {
        uint64_t n = 0;
        std::memcpy(&n, part.data(), sizeof n);
        const char* c = part.data() + sizeof n;
        auto take = [&](auto& v, size_t count) {
            using T = typename std::decay_t<decltype(v)>::value_type;
            const size_t first = v.size();
            v.resize(first + count);
            std::memcpy(v.data() + first, c, count * sizeof(T));
            c += count * sizeof(T);
        };
        take(g.x, n * d);
        take(g.v, n * d);
        take(g.rho, n);
        take(g.p, n);
        take(g.id, n);
    }
    return g;
}

}  // namespace

OutputDir::OutputDir(std::string dir, FrameFormat format, const OutputProgress& progress,
                     const std::vector<ProbeDef>& probes, Communicator* comm)
    : dir_(std::move(dir)), format_(format), comm_(comm && comm->size() > 1 ? comm : nullptr), frames_(progress.frames) {
    series_.restore(progress.series);
    stats_.restore(progress.stats_rows, progress.stats_count);
    if (!probes.empty()) {
        probes_ = std::make_unique<ProbeTable>(probes);
        probes_->restore(progress.probe_rows, progress.probe_count);
    }
    std::string failure;
    if (!comm_ || comm_->rank() == 0) {
        try {
            open_dir();
            std::error_code ec;
            static const std::regex numbered(R"(frame_([0-9]+)(_p[0-9]+)?\.(vtp|pvtp|csv))"),
                last_good(R"(last_good(_p[0-9]+)?\.(vtp|pvtp|csv))");
            for (const fs::directory_entry& entry : fs::directory_iterator(dir_, ec)) {
                if (!entry.is_regular_file()) continue;
                const std::string name = entry.path().filename().string();
                std::smatch m;
                const bool later = std::regex_match(name, m, numbered) && std::stoull(m[1].str()) >= progress.frames;
                if (later || std::regex_match(name, last_good)) fs::remove(entry.path(), ec);
            }
            if (format_ == FrameFormat::vtk) write_file_atomic(path("frames.pvd"), series_.text());
            write_file_atomic(path("stats.csv"), stats_.text());
            if (probes_) write_file_atomic(path("probes.csv"), probes_->text());
        } catch (const IoError& e) {
            if (!comm_) throw;
            failure = e.what();
        }
    }
    if (comm_) agree(failure);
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

void OutputDir::write_scene(const std::string& scene_json) {
    std::string failure;
    try {
        if (!comm_ || comm_->rank() == 0) write_file_atomic(path("scene.json"), scene_json);
    } catch (const IoError& e) {
        if (!comm_) throw;
        failure = e.what();
    }
    if (comm_) agree(failure);
}

void OutputDir::write_boundary(const Simulation& sim) {
    std::string failure;
    try {
        // Every rank holds all boundary particles: rank 0 writes them.
        if (!comm_ || comm_->rank() == 0) {
            if (format_ == FrameFormat::vtk) write_file_atomic(path("boundary.vtp"), vtp_frame(boundary_frame(sim)));
            if (format_ == FrameFormat::csv) write_file_atomic(path("boundary.csv"), csv_frame(boundary_frame(sim)));
        }
    } catch (const IoError& e) {
        if (!comm_) throw;
        failure = e.what();
    }
    if (comm_) agree(failure);
}

Stats OutputDir::write_state(const Simulation& sim, const std::string& stem, double solver_iterations,
                            double divergence_iterations) {
    if (comm_) {
        // The collective parts first (statistics, the gathered CSV frame), then each rank's writes; a failure
        // on any rank is thrown on all.
        const Stats stats = sim.stats();
        const bool root = comm_->rank() == 0;
        std::vector<std::vector<char>> parts;
        if (format_ == FrameFormat::csv) parts = comm_->gather(frame_bytes(sim));
        const std::vector<double> probe_values = sim.probe_values();  // every rank's particles, on every rank
        std::string failure;
        try {
            const FrameData frame = fluid_frame(sim);
            if (format_ == FrameFormat::vtk) {
                char piece[48];
                std::snprintf(piece, sizeof piece, "_p%d.vtp", comm_->rank());
                write_file_atomic(path(stem + piece), vtp_frame(frame));
                if (root) {
                    std::vector<std::string> pieces;
                    for (int r = 0; r < comm_->size(); ++r) {
                        std::snprintf(piece, sizeof piece, "_p%d.vtp", r);
                        pieces.push_back(stem + piece);
                    }
                    write_file_atomic(path(stem + ".pvtp"), pvtp_frame(frame, pieces));
                }
            } else if (format_ == FrameFormat::csv && root) {
                const GatheredFrame all = gathered(parts, static_cast<size_t>(sim.dimension()));
                write_file_atomic(path(stem + ".csv"), csv_frame(all.view(sim.dimension(), sim.time())));
            }
            if (root) {
                if (format_ == FrameFormat::vtk) {
                    series_.add(stem + ".pvtp", frame.time);
                    write_file_atomic(path("frames.pvd"), series_.text());
                }
                stats_.add(stats, solver_iterations, divergence_iterations);
                write_file_atomic(path("stats.csv"), stats_.text());
                if (!sim.def().probes.empty()) {
                    if (!probes_) probes_ = std::make_unique<ProbeTable>(sim.def().probes);
                    probes_->add(stats.time, probe_values);
                    write_file_atomic(path("probes.csv"), probes_->text());
                }
            }
        } catch (const IoError& e) {
            failure = e.what();
        }
        agree(failure);
        return stats;
    }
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
