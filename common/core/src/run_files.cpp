// SPDX-License-Identifier: MIT
// RunFiles: a run's inputs and outputs told apart by identity, its outputs committed together.
#include "fap/run_files.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <system_error>
#include <utility>

#include "fap/error.hpp"
#include "output_paths.hpp"

namespace fap {
namespace fs = std::filesystem;
namespace {

/// What a name stands for: an existing file's device and inode, or where a new one would be.
struct Identity {
    bool exists = false;
    bool stream = false;  ///< a character device or a FIFO
    dev_t dev = 0;
    ino_t ino = 0;
    fs::path where;  ///< absolute, links resolved (the canonical folder + name for a new file)
};

Identity identify(const fs::path& given) {
    const fs::path p = detail::without_trailing_separator(given);
    Identity id;
    std::error_code ec;
    struct stat st {};
    if (::stat(p.c_str(), &st) == 0) {
        id.exists = true;
        id.stream = S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode);
        id.dev = st.st_dev;
        id.ino = st.st_ino;
        id.where = fs::canonical(p, ec);
    } else {
        id.where = fs::weakly_canonical(fs::absolute(detail::follow_links(p), ec), ec);
    }
    if (ec || id.where.empty()) {
        id.where = fs::absolute(p, ec).lexically_normal();
    }
    return id;
}

bool same(const Identity& a, const Identity& b) {
    if (a.stream || b.stream || a.exists != b.exists) {
        return false;
    }
    return a.exists ? a.dev == b.dev && a.ino == b.ino : a.where == b.where;
}

/// True when `inner` lies strictly inside the folder `outer`.
bool inside(const fs::path& inner, const fs::path& outer) {
    const auto [o, i] = std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end());
    return o == outer.end() && i != inner.end();
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

}  // namespace

bool same_file(const fs::path& a, const fs::path& b) { return same(identify(a), identify(b)); }

void RunFiles::input(std::string flag, const fs::path& path) {
    if (!path.empty()) {
        files_.push_back({std::move(flag), path, OutputKind::Stream, false});
    }
}

void RunFiles::output(std::string flag, const fs::path& path, OutputKind kind) {
    if (!path.empty()) {
        files_.push_back({std::move(flag), path, kind, true});
    }
}

void RunFiles::check_names() const {
    std::vector<Identity> ids;
    ids.reserve(files_.size());
    for (const File& f : files_) {
        ids.push_back(identify(f.path));
    }
    for (std::size_t i = 0; i < files_.size(); ++i) {
        const File& a = files_[i];
        for (std::size_t j = 0; j < files_.size(); ++j) {
            const File& b = files_[j];
            if (i == j || !a.output) {
                continue;
            }
            if (same(ids[i], ids[j])) {
                const bool one_name = a.path.string() == b.path.string();
                if (!b.output) {
                    throw UsageError(a.flag + " " + quoted(a.path) + " is the " + b.flag +
                                     (one_name ? "" : " " + quoted(b.path) + " (the same file)") +
                                     ": an output must not overwrite an input");
                }
                if (j > i) {
                    throw UsageError(a.flag + " " + quoted(a.path) + " and " + b.flag + " " +
                                     quoted(b.path) +
                                     " are the same file; give each output a name of its own");
                }
            }
            if (a.kind == OutputKind::Folder && inside(ids[j].where, ids[i].where)) {
                throw UsageError(b.flag + " " + quoted(b.path) + " lies inside the " + a.flag +
                                 " folder " + quoted(a.path) +
                                 ", which is replaced as a whole at the end; put it elsewhere");
            }
        }
    }
}

void RunFiles::check() const {
    check_names();
    for (const File& f : files_) {
        if (f.output) {
            check_output(f.path, f.kind);
        }
    }
}

void RunFiles::add(std::function<void()> finish, std::function<void()> commit) {
    writers_.push_back({std::move(finish), std::move(commit)});
}

void RunFiles::commit() {
    for (const Writer& w : writers_) {
        w.finish();
    }
    for (const Writer& w : writers_) {
        w.commit();
    }
}

}  // namespace fap
