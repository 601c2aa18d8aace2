#include "job/manifest.h"

#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "image/image_io.h"
#include "job/frames.h"

namespace mdlc::job {

double nowSeconds() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
}

Manifest::Summary Manifest::summary() const {
    Summary s;
    for (const FrameRecord& r : records) {
        if (r.status == "done") {
            ++s.done;
            s.seconds += r.seconds;
            s.rays += r.rays;
        } else if (r.status == "skipped") {
            ++s.skipped;
        } else if (r.status == "failed") {
            ++s.failed;
        } else {
            ++s.pending;
        }
    }
    return s;
}

nlohmann::json Manifest::toJson() const {
    nlohmann::json j;
    j["version"] = 1;
    j["scene"] = scene;
    j["frames"] = frames;
    j["output"] = output;
    j["host"] = host;
    j["started"] = started;
    j["updated"] = updated;
    j["options"] = options;
    const Summary s = summary();
    j["summary"] = {{"frames", records.size()},
                    {"done", s.done},
                    {"skipped", s.skipped},
                    {"failed", s.failed},
                    {"pending", s.pending},
                    {"seconds", s.seconds},
                    {"rays", s.rays}};
    j["frame_records"] = nlohmann::json::array();
    j["failures"] = nlohmann::json::array();
    for (const FrameRecord& r : records) {
        nlohmann::json f = {{"frame", r.frame},     {"status", r.status},
                            {"output", r.output},   {"seconds", r.seconds},
                            {"rays", r.rays},       {"seed", r.seed},
                            {"rebuilt", r.rebuilt}, {"shared_meshes", r.sharedMeshes}};
        if (!r.message.empty()) f["message"] = r.message;
        j["frame_records"].push_back(f);
        if (r.status == "failed")
            j["failures"].push_back({{"frame", r.frame}, {"message", r.message}});
    }
    return j;
}

Manifest Manifest::fromJson(const nlohmann::json& j) {
    Manifest m;
    m.scene = j.value("scene", "");
    m.frames = j.value("frames", "");
    m.output = j.value("output", "");
    m.host = j.value("host", "");
    m.started = j.value("started", 0.0);
    m.updated = j.value("updated", 0.0);
    m.options = j.value("options", nlohmann::json::object());
    for (const auto& f : j.at("frame_records")) {
        FrameRecord r;
        r.frame = f.at("frame").get<int>();
        r.status = f.at("status").get<std::string>();
        r.output = f.value("output", "");
        r.seconds = f.value("seconds", 0.0);
        r.rays = f.value("rays", uint64_t{0});
        r.seed = f.value("seed", uint64_t{0});
        r.rebuilt = f.value("rebuilt", std::vector<std::string>{});
        r.sharedMeshes = f.value("shared_meshes", 0);
        r.message = f.value("message", "");
        m.records.push_back(r);
    }
    return m;
}

void Manifest::write(const std::string& path) const {
    nlohmann::json j = toJson();
    if (started > 0.0) j["updated"] = nowSeconds();
    image::writeFileAtomic(path, j.dump(2) + "\n");
}

Manifest Manifest::read(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error("cannot read manifest " + path);
    std::stringstream ss;
    ss << in.rdbuf();
    try {
        return fromJson(nlohmann::json::parse(ss.str()));
    } catch (const nlohmann::json::exception& e) {
        throw Error("manifest " + path + " is malformed: " + e.what());
    }
}

std::string defaultManifestPath(const std::string& exrPattern) {
    namespace fs = std::filesystem;
    fs::path p(exrPattern);
    std::string stem = p.stem().string();
    // Drop the frame field and the separators around it: "shot.####" -> "shot".
    std::string bare;
    for (size_t i = 0; i < stem.size(); ++i) {
        if (stem[i] == '#') continue;
        bare += stem[i];
    }
    const std::string& noField = bare;
    // printf fields: remove "%d" / "%0Nd".
    std::string cleaned;
    for (size_t i = 0; i < noField.size(); ++i) {
        if (noField[i] == '%') {
            size_t j = i + 1;
            while (j < noField.size() && std::isdigit(static_cast<unsigned char>(noField[j]))) ++j;
            if (j < noField.size() && noField[j] == 'd') {
                i = j;
                continue;
            }
        }
        cleaned += noField[i];
    }
    while (!cleaned.empty() &&
           (cleaned.back() == '.' || cleaned.back() == '_' || cleaned.back() == '-'))
        cleaned.pop_back();
    if (cleaned.empty()) cleaned = "frames";
    return (p.parent_path() / (cleaned + ".manifest.json")).string();
}

Manifest mergeManifests(const std::vector<Manifest>& runs, const std::vector<int>& expected,
                        const std::string& exrPattern) {
    Manifest out;
    out.output = exrPattern;
    out.frames = formatFrames(expected);
    std::map<int, FrameRecord> best;
    for (const Manifest& m : runs) {
        if (out.scene.empty()) out.scene = m.scene;
        if (out.options.is_null() || out.options.empty()) out.options = m.options;
        for (const FrameRecord& r : m.records) {
            auto it = best.find(r.frame);
            if (it == best.end()) {
                best[r.frame] = r;
                continue;
            }
            FrameRecord& b = it->second;
            // A completion wins (the first render's numbers are kept over a later skip); a
            // failure wins over pending.
            if (r.status == "done" && b.status != "done")
                b = r;
            else if (r.complete() && !b.complete())
                b = r;
            else if (r.status == "failed" && !b.complete())
                b = r;
        }
    }
    for (int f : expected) {
        auto it = best.find(f);
        if (it != best.end()) {
            out.records.push_back(it->second);
        } else {
            FrameRecord r;
            r.frame = f;
            r.output = expandPattern(exrPattern, f);
            out.records.push_back(r);
        }
    }
    return out;
}

}  // namespace mdlc::job
