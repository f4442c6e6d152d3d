#include "io/formats.h"

#include <cstdio>
#include <cstring>
#include <numeric>

namespace rivulet {

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the VTK writer writes the host's byte order and declares it little-endian"
#endif

namespace {

/// Row order: by stable id when ids are known, so that row k is particle k in every frame.
std::vector<size_t> id_order(const FrameData& f) {
    std::vector<size_t> order(f.count);
    if (!f.ids) {
        std::iota(order.begin(), order.end(), size_t{0});
        return order;
    }
    bool permutation = true;
    std::vector<char> seen(f.count, 0);
    for (size_t i = 0; i < f.count && permutation; ++i) {
        const size_t id = f.ids[i];
        if (id >= f.count || seen[id]) permutation = false;
        else {
            seen[id] = 1;
            order[id] = i;
        }
    }
    if (!permutation) std::iota(order.begin(), order.end(), size_t{0});
    return order;
}

void append_float(std::string& out, float x) {
    char buf[32];
    const int n = std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(x));
    out.append(buf, static_cast<size_t>(n));
}

/// Appends one VTK appended-data block: a UInt64 byte count followed by the bytes.
void append_block(std::string& data, const void* bytes, uint64_t size) {
    data.append(reinterpret_cast<const char*>(&size), sizeof size);
    data.append(static_cast<const char*>(bytes), size);
}

}  // namespace

FrameData fluid_frame(const Simulation& sim) {
    FrameData f;
    f.dimension = sim.dimension();
    f.count = sim.fluid_count();
    f.time = sim.time();
    f.positions = sim.positions();
    f.velocities = sim.velocities();
    f.densities = sim.densities();
    f.pressures = sim.pressures();
    f.ids = sim.ids();
    return f;
}

FrameData boundary_frame(const Simulation& sim) {
    FrameData f;
    f.dimension = sim.dimension();
    f.count = sim.boundary_count();
    f.time = sim.time();
    f.positions = sim.boundary_positions();
    return f;
}

std::string time_text(double t) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", t);
    return buf;
}

std::string csv_frame(const FrameData& f) {
    const int d = f.dimension;
    const bool full = f.velocities != nullptr;
    std::string out;
    if (d == 3)
        out = full ? "x,y,z,vx,vy,vz,density,pressure\n" : "x,y,z\n";
    else
        out = full ? "x,y,vx,vy,density,pressure\n" : "x,y\n";
    out.reserve(out.size() + f.count * (full ? 12 * (2 * d + 2) : 12 * d));
    for (size_t i : id_order(f)) {
        for (int k = 0; k < d; ++k) {
            if (k) out += ',';
            append_float(out, f.positions[i * d + k]);
        }
        if (full) {
            for (int k = 0; k < d; ++k) {
                out += ',';
                append_float(out, f.velocities[i * d + k]);
            }
            out += ',';
            append_float(out, f.densities ? f.densities[i] : 0.0f);
            out += ',';
            append_float(out, f.pressures ? f.pressures[i] : 0.0f);
        }
        out += '\n';
    }
    return out;
}

std::string vtp_frame(const FrameData& f) {
    const int d = f.dimension;
    const size_t n = f.count;
    const std::vector<size_t> order = id_order(f);
    std::string xml, data;
    uint64_t offset = 0;
    char buf[256];
    auto array_tag = [&](const char* type, const char* name, int components, const void* bytes, uint64_t size) {
        std::snprintf(buf, sizeof buf,
                      "        <DataArray type=\"%s\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"appended\" "
                      "offset=\"%llu\"/>\n",
                      type, name, components, static_cast<unsigned long long>(offset));
        xml += buf;
        append_block(data, bytes, size);
        offset = data.size();
    };
    auto vec3 = [&](const float* src) {
        std::vector<float> v(3 * n, 0.0f);
        for (size_t j = 0; j < n; ++j)
            for (int k = 0; k < d; ++k) v[3 * j + k] = src[order[j] * d + k];
        return v;
    };
    auto scalar = [&](const float* src) {
        std::vector<float> v(n);
        for (size_t j = 0; j < n; ++j) v[j] = src[order[j]];
        return v;
    };

    xml += "<?xml version=\"1.0\"?>\n";
    xml += "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
    xml += "  <PolyData>\n";
    xml += "    <FieldData>\n";
    std::snprintf(buf, sizeof buf,
                  "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">%.17g"
                  "</DataArray>\n",
                  f.time);
    xml += buf;
    xml += "    </FieldData>\n";
    std::snprintf(buf, sizeof buf,
                  "    <Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"%zu\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                  "NumberOfPolys=\"0\">\n",
                  n, n);
    xml += buf;
    const bool fields = f.velocities || f.densities || f.pressures || f.ids;
    if (fields) {
        xml += "      <PointData Scalars=\"density\" Vectors=\"velocity\">\n";
        if (f.densities) {
            const std::vector<float> v = scalar(f.densities);
            array_tag("Float32", "density", 1, v.data(), v.size() * sizeof(float));
        }
        if (f.pressures) {
            const std::vector<float> v = scalar(f.pressures);
            array_tag("Float32", "pressure", 1, v.data(), v.size() * sizeof(float));
        }
        if (f.velocities) {
            const std::vector<float> v = vec3(f.velocities);
            array_tag("Float32", "velocity", 3, v.data(), v.size() * sizeof(float));
        }
        if (f.ids) {
            std::vector<uint32_t> v(n);
            for (size_t j = 0; j < n; ++j) v[j] = f.ids[order[j]];
            array_tag("UInt32", "id", 1, v.data(), v.size() * sizeof(uint32_t));
        }
        xml += "      </PointData>\n";
    }
    xml += "      <Points>\n";
    {
        const std::vector<float> v = vec3(f.positions);
        array_tag("Float32", "Points", 3, v.data(), v.size() * sizeof(float));
    }
    xml += "      </Points>\n";
    xml += "      <Verts>\n";
    {
        std::vector<int64_t> connectivity(n), offsets(n);
        for (size_t j = 0; j < n; ++j) {
            connectivity[j] = static_cast<int64_t>(j);
            offsets[j] = static_cast<int64_t>(j + 1);
        }
        array_tag("Int64", "connectivity", 1, connectivity.data(), n * sizeof(int64_t));
        array_tag("Int64", "offsets", 1, offsets.data(), n * sizeof(int64_t));
    }
    xml += "      </Verts>\n";
    xml += "    </Piece>\n";
    xml += "  </PolyData>\n";
    xml += "  <AppendedData encoding=\"raw\">\n   _";
    xml += data;
    xml += "\n  </AppendedData>\n";
    xml += "</VTKFile>\n";
    return xml;
}

std::string pvtp_frame(const FrameData& f, const std::vector<std::string>& pieces) {
    std::string xml = "<?xml version=\"1.0\"?>\n";
    xml += "<VTKFile type=\"PPolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
    xml += "  <PPolyData GhostLevel=\"0\">\n";
    if (f.velocities || f.densities || f.pressures || f.ids) {
        xml += "    <PPointData Scalars=\"density\" Vectors=\"velocity\">\n";
        if (f.densities) xml += "      <PDataArray type=\"Float32\" Name=\"density\" NumberOfComponents=\"1\"/>\n";
        if (f.pressures) xml += "      <PDataArray type=\"Float32\" Name=\"pressure\" NumberOfComponents=\"1\"/>\n";
        if (f.velocities) xml += "      <PDataArray type=\"Float32\" Name=\"velocity\" NumberOfComponents=\"3\"/>\n";
        if (f.ids) xml += "      <PDataArray type=\"UInt32\" Name=\"id\" NumberOfComponents=\"1\"/>\n";
        xml += "    </PPointData>\n";
    }
    xml += "    <PPoints>\n      <PDataArray type=\"Float32\" Name=\"Points\" NumberOfComponents=\"3\"/>\n    </PPoints>\n";
    for (const std::string& piece : pieces) xml += "    <Piece Source=\"" + piece + "\"/>\n";
    xml += "  </PPolyData>\n</VTKFile>\n";
    return xml;
}

void PvdSeries::add(const std::string& file, double time) { entries_.emplace_back(file, time); }

std::string PvdSeries::text() const {
    std::string out = "<?xml version=\"1.0\"?>\n";
    out += "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
    for (const auto& [file, time] : entries_)
        out += "    <DataSet timestep=\"" + time_text(time) + "\" group=\"\" part=\"0\" file=\"" + file + "\"/>\n";
    out += "  </Collection>\n</VTKFile>\n";
    return out;
}

const char* StatsTable::header() {
    return "time,step,dt,particles,density_error_avg,density_error_max,kinetic_energy,potential_energy,max_speed,"
           "solver_iterations,divergence_iterations";
}

void StatsTable::add(const Stats& s, double solver_iterations, double divergence_iterations) {
    char buf[512];
    std::snprintf(buf, sizeof buf, "%s,%llu,%.6g,%zu,%.6g,%.6g,%.12g,%.12g,%.6g,%.4g,%.4g\n", time_text(s.time).c_str(),
                  static_cast<unsigned long long>(s.step), s.dt, s.particles, s.density_error_avg,
                  s.density_error_max, s.kinetic_energy, s.potential_energy, s.max_speed, solver_iterations,
                  divergence_iterations);
    body_ += buf;
    ++rows_;
}

std::string StatsTable::text() const { return std::string(header()) + "\n" + body_; }

ProbeTable::ProbeTable(const std::vector<ProbeDef>& probes) : header_("time") {
    for (const ProbeDef& probe : probes) header_ += "," + probe.name;
}

void ProbeTable::add(double time, const std::vector<double>& values) {
    body_ += time_text(time);
    char buf[40];
    for (double v : values) {
        std::snprintf(buf, sizeof buf, ",%.9g", v);
        body_ += buf;
    }
    body_ += "\n";
    ++rows_;
}

std::string ProbeTable::text() const { return header_ + "\n" + body_; }

}  // namespace rivulet
