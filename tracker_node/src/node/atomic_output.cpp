// SPDX-License-Identifier: MIT
// AtomicOutput: temp-name-then-rename, so readers never see a half-written output.
#include "node/atomic_output.hpp"

#include <unistd.h>

#include <system_error>

#include "fap/error.hpp"

namespace tracker::node {
namespace fs = std::filesystem;

void require_output_folder(const fs::path& path) {
    const fs::path parent = path.parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec)) {
        throw fap::InputError("cannot write '" + path.string() + "': folder '" + parent.string() +
                              "' does not exist");
    }
}

AtomicOutput::AtomicOutput(fs::path final_path) : final_(std::move(final_path)) {
    require_output_folder(final_);
    temp_ = final_;
    temp_.replace_filename(final_.stem().string() + ".partial-" + std::to_string(::getpid()) +
                           final_.extension().string());
}

AtomicOutput::~AtomicOutput() {
    if (!committed_) {
        std::error_code ec;
        fs::remove(temp_, ec);
    }
}

void AtomicOutput::commit() {
    std::error_code ec;
    fs::rename(temp_, final_, ec);
    if (ec) {
        throw fap::InputError("cannot write '" + final_.string() + "': renaming '" +
                              temp_.string() + "' failed: " + ec.message());
    }
    committed_ = true;
}

AtomicTextFile::AtomicTextFile(fs::path final_path) : file_(std::move(final_path)) {
    out_.open(file_.temp_path(), std::ios::binary | std::ios::trunc);
    if (!out_) {
        throw fap::InputError("cannot write '" + file_.final_path().string() +
                              "': cannot create '" + file_.temp_path().string() + "'");
    }
}

void AtomicTextFile::commit() {
    out_.flush();
    const bool ok = static_cast<bool>(out_);
    out_.close();
    if (!ok || out_.fail()) {
        throw fap::InputError("cannot write '" + file_.final_path().string() +
                              "': write error (disk full?)");
    }
    file_.commit();
}

void write_text_file_atomic(const fs::path& path, const std::string& text) {
    AtomicTextFile f(path);
    f.stream() << text;
    f.commit();
}

}  // namespace tracker::node
