#include "io/checkpoint.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"

namespace rivulet {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'R', 'I', 'V', 'C', 'K', 'P', 'T', '\n'};
constexpr uint32_t kByteOrderMark = 0x01020304u;

constexpr std::array<uint32_t, 256> crc_table() {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
        uint32_t c = n;
        for (int k = 0; k < 8; ++k) c = c & 1u ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        t[n] = c;
    }
    return t;
}
constexpr std::array<uint32_t, 256> kCrcTable = crc_table();

// Appends little-endian values and length-prefixed strings (this build writes on little-endian machines
// only: the byte-order mark says so, and the reader checks it).
class Writer {
public:
    template <class T>
    void put(T v) {
        out.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    void put_string(const std::string& s) {
        put(static_cast<uint32_t>(s.size()));
        out += s;
    }
    std::string out;
};

// Reads what Writer wrote; throws CheckpointError "<path>: truncated ..." past the end.
class Reader {
public:
    Reader(const std::string& bytes, size_t begin, const std::string& path) : s_(bytes), pos_(begin), path_(path) {}
    template <class T>
    T get(const char* what) {
        need(sizeof(T), what);
        T v;
        std::memcpy(&v, s_.data() + pos_, sizeof v);
        pos_ += sizeof v;
        return v;
    }
    std::string get_string(const char* what) {
        const uint32_t n = get<uint32_t>(what);
        need(n, what);
        std::string v = s_.substr(pos_, n);
        pos_ += n;
        return v;
    }
    void need(uint64_t n, const char* what) const {
        if (n > s_.size() - pos_)
            throw CheckpointError(path_ + ": truncated: the file ends inside its " + what + " (" + std::to_string(s_.size()) +
                                  " bytes)");
    }
    void skip(uint64_t n) { pos_ += n; }
    size_t pos() const { return pos_; }

private:
    const std::string& s_;
    size_t pos_;
    const std::string& path_;
};

std::string hex32(uint32_t v) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "0x%08x", v);
    return buf;
}

// write(2) in full, or false with errno set.
bool write_all(int fd, const char* data, size_t n) {
    while (n > 0) {
        const ssize_t w = ::write(fd, data, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            return false;
        }
        data += w;
        n -= static_cast<size_t>(w);
    }
    return true;
}

// fsync of a directory, so that a rename or a new entry in it survives a crash.
bool sync_dir(const std::string& dir) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (fd < 0) return false;
    const bool ok = ::fsync(fd) == 0;
    ::close(fd);
    return ok;
}

}  // namespace

uint32_t crc32(const void* data, size_t n) {
    const unsigned char* p = static_cast<const unsigned char*>(data);
    uint32_t c = 0xFFFFFFFFu;
    for (size_t k = 0; k < n; ++k) c = kCrcTable[(c ^ p[k]) & 0xFFu] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

std::string checkpoint_file(const std::string& out_dir) {
    return (fs::path(out_dir) / "checkpoint" / "checkpoint.bin").string();
}

std::string encode_checkpoint(const Checkpoint& c) {
    nlohmann::json run;
    run["scene_name"] = c.scene_name;
    run["threads"] = c.threads;
    run["checkpoint_every"] = c.checkpoint_every;
    run["next_checkpoint"] = c.next_checkpoint;
    run["next_frame"] = c.next_frame;
    run["time"] = c.time;
    nlohmann::json series = nlohmann::json::array();
    for (const auto& [file, t] : c.output.series) series.push_back({file, t});
    run["output"] = {{"frames", c.output.frames},           {"series", series},
                     {"stats_rows", c.output.stats_rows},   {"stats_count", c.output.stats_count},
                     {"probe_rows", c.output.probe_rows},   {"probe_count", c.output.probe_count}};

    Writer payload;
    payload.put_string(run.dump());
    payload.put_string(c.scene_json);
    payload.put(static_cast<uint64_t>(c.state.size()));
    for (const StateBlock& b : c.state) {
        payload.put_string(b.name);
        payload.put(static_cast<uint64_t>(b.bytes.size()));
        payload.out.append(reinterpret_cast<const char*>(b.bytes.data()), b.bytes.size());
    }

    Writer file;
    file.out.append(kMagic, sizeof kMagic);
    file.put(kCheckpointFormat);
    file.put(kByteOrderMark);
    file.put_string(version());
    file.put(static_cast<uint32_t>(c.dimension));
    file.put(c.fluid_count);
    file.put(c.boundary_count);
    file.put(static_cast<uint64_t>(payload.out.size()));
    file.put(crc32(payload.out.data(), payload.out.size()));
    file.out += payload.out;
    return file.out;
}

Checkpoint decode_checkpoint(const std::string& bytes, const std::string& path) {
    if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
        throw CheckpointError(path + ": not a Rivulet checkpoint (it does not start with \"RIVCKPT\")");
    Reader head(bytes, sizeof kMagic, path);
    const uint32_t format = head.get<uint32_t>("header");
    if (format != kCheckpointFormat)
        throw CheckpointError(path + ": checkpoint format version " + std::to_string(format) + "; this build reads version " +
                              std::to_string(kCheckpointFormat) + " only");
    if (head.get<uint32_t>("header") != kByteOrderMark)
        throw CheckpointError(path + ": written on a machine of another byte order");
    const std::string written_by = head.get_string("header");
    if (written_by != version())
        throw CheckpointError(path + ": written by Rivulet " + written_by + "; this is Rivulet " + version() +
                              " (a checkpoint continues only in the version that wrote it)");
    Checkpoint c;
    c.dimension = static_cast<int>(head.get<uint32_t>("header"));
    c.fluid_count = head.get<uint64_t>("header");
    c.boundary_count = head.get<uint64_t>("header");
    const uint64_t payload_bytes = head.get<uint64_t>("header");
    const uint32_t crc = head.get<uint32_t>("header");
    const size_t begin = head.pos();
    if (bytes.size() - begin != payload_bytes)
        throw CheckpointError(path + ": " + (bytes.size() - begin < payload_bytes ? "truncated" : "corrupted") +
                              ": the header gives " + std::to_string(payload_bytes) + " payload bytes, the file has " +
                              std::to_string(bytes.size() - begin));
    const uint32_t actual = crc32(bytes.data() + begin, payload_bytes);
    if (actual != crc)
        throw CheckpointError(path + ": corrupted: the payload's CRC-32 is " + hex32(actual) + ", the header says " + hex32(crc));

    Reader in(bytes, begin, path);
    try {
        const nlohmann::json run = nlohmann::json::parse(in.get_string("run options"));
        c.scene_name = run.at("scene_name").get<std::string>();
        c.threads = run.at("threads").get<int>();
        c.checkpoint_every = run.at("checkpoint_every").get<double>();
        c.next_checkpoint = run.at("next_checkpoint").get<double>();
        c.next_frame = run.at("next_frame").get<uint64_t>();
        c.time = run.at("time").get<double>();
        const nlohmann::json& out = run.at("output");
        c.output.frames = out.at("frames").get<size_t>();
        for (const nlohmann::json& e : out.at("series")) c.output.series.emplace_back(e.at(0).get<std::string>(), e.at(1).get<double>());
        c.output.stats_rows = out.at("stats_rows").get<std::string>();
        c.output.stats_count = out.at("stats_count").get<size_t>();
        c.output.probe_rows = out.at("probe_rows").get<std::string>();
        c.output.probe_count = out.at("probe_count").get<size_t>();
    } catch (const nlohmann::json::exception& e) {
        throw CheckpointError(path + ": corrupted run options: " + e.what());
    }
    c.scene_json = in.get_string("scene");
    const uint64_t blocks = in.get<uint64_t>("state");
    for (uint64_t k = 0; k < blocks; ++k) {
        StateBlock b;
        b.name = in.get_string("state");
        const uint64_t n = in.get<uint64_t>("state");
        in.need(n, "state");
        const unsigned char* p = reinterpret_cast<const unsigned char*>(bytes.data() + in.pos());
        b.bytes.assign(p, p + n);
        in.skip(n);
        c.state.push_back(std::move(b));
    }
    if (in.pos() != bytes.size())
        throw CheckpointError(path + ": corrupted: " + std::to_string(bytes.size() - in.pos()) + " bytes after the last state block");
    return c;
}

void write_checkpoint(const std::string& out_dir, const Checkpoint& checkpoint) {
    const std::string path = checkpoint_file(out_dir);
    const std::string folder = fs::path(path).parent_path().string();
    std::error_code ec;
    if (fs::create_directories(folder, ec)) sync_dir(out_dir);
    if (ec) throw IoError("cannot write " + path + ": " + ec.message());
    const std::string bytes = encode_checkpoint(checkpoint);
    const std::string temp = path + ".part";
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) throw IoError("cannot write " + path + ": " + std::strerror(errno));
    const bool ok = write_all(fd, bytes.data(), bytes.size()) && ::fsync(fd) == 0;
    const int err = errno;
    const bool closed = ::close(fd) == 0;
    if (!ok || !closed) {
        std::remove(temp.c_str());
        throw IoError("cannot write " + path + ": " + std::strerror(ok ? errno : err));
    }
    if (std::rename(temp.c_str(), path.c_str()) != 0) {
        const int rename_errno = errno;
        std::remove(temp.c_str());
        throw IoError("cannot write " + path + ": " + std::strerror(rename_errno));
    }
    if (!sync_dir(folder)) throw IoError("cannot write " + path + ": " + std::strerror(errno));
}

Checkpoint read_checkpoint(const std::string& out_dir) {
    const std::string path = checkpoint_file(out_dir);
    std::ifstream f(path, std::ios::binary);
    if (!f) {
        std::error_code ec;
        if (!fs::is_directory(out_dir, ec)) throw CheckpointError(out_dir + ": no such output directory");
        throw CheckpointError(path + ": no checkpoint (`rivulet run ... --checkpoint-every SECONDS` writes one)");
    }
    std::ostringstream bytes;
    bytes << f.rdbuf();
    if (f.bad()) throw CheckpointError(path + ": cannot be read: " + std::strerror(errno));
    return decode_checkpoint(bytes.str(), path);
}

}  // namespace rivulet
