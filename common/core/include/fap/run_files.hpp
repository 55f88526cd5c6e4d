// SPDX-License-Identifier: MIT
// The files of one run: every input and output named before any work, told apart by identity,
// and the outputs finished and put in place together.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fap/atomic_output.hpp"

namespace fap {

/// True when `a` and `b` name one file: the same existing file (device and inode, so through
/// "./", "..", hard and symbolic links alike), or, for names that do not exist yet, the same
/// canonical folder and name (a dangling link counts as the name it points to). A character
/// device or a FIFO (/dev/null, /dev/stdout, a named pipe) is a stream, not a file that can be
/// overwritten: it is never the same file as anything.
[[nodiscard]] bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

/// The inputs and outputs of one run, and the writers of its outputs.
///
/// A program lists every file it reads and every file it writes (derived names too, e.g. the
/// image beside a points JSON) with the flag that names it, and calls check() before any work.
/// Its writers are then added as they are created, and commit() at the end finishes every one
/// (flush, close, check) before it commits any (rename), so that a failure of one (a full disk)
/// leaves none of them behind. A writer not committed removes its temporary when destroyed.
///
///     fap::RunFiles files;
///     files.input("--input", o.input);
///     files.output("--stats-json", o.stats_json);
///     files.output("--overlay", o.overlay, fap::OutputKind::File);
///     files.check();
///     fap::AtomicFile stats(o.stats_json);
///     files.add(stats);
///     ...  // the run
///     stats.stream() << json;
///     files.commit();
class RunFiles {
public:
    /// A file the run reads; `flag` names it in messages ("--fap", "the reference"). An empty
    /// path (not requested) is ignored.
    void input(std::string flag, const std::filesystem::path& path);
    /// A file or folder the run writes, written as `kind` says (see OutputKind). An empty path
    /// (not requested) is ignored.
    void output(std::string flag, const std::filesystem::path& path,
                OutputKind kind = OutputKind::Stream);

    /// Throws UsageError naming both flags and the file when two outputs are one file, an output
    /// is one of the inputs, or a file lies inside a Folder output (replaced as a whole). Looks at
    /// the file system (identity), writes nothing: a command-line parser calls it.
    void check_names() const;
    /// check_names(), then check_output() on every output: throws InputError naming the file when
    /// one cannot be written (its folder missing or not writable, a folder under a file's name).
    void check() const;

    /// The writer of one output: `finish` completes and checks it, `commit` puts it in place.
    void add(std::function<void()> finish, std::function<void()> commit);
    /// A writer with finish() and commit() members (AtomicFile, FapRecorder, VideoFileWriter...),
    /// kept by reference: it must outlive commit().
    template <typename Writer>
    void add(Writer& writer) {
        add([&writer] { writer.finish(); }, [&writer] { writer.commit(); });
    }
    /// As add(*writer) when the output was requested (the optional is set / the pointer is not
    /// null).
    template <typename Writer>
    void add(std::optional<Writer>& writer) {
        if (writer) {
            add(*writer);
        }
    }
    template <typename Writer>
    void add(std::unique_ptr<Writer>& writer) {
        if (writer) {
            add(*writer);
        }
    }

    /// Finishes every writer added, in order, then commits every one, in order. Throws the first
    /// writer's error (InputError naming its file); then nothing has been renamed when it was a
    /// finish() that failed.
    void commit();

private:
    struct File {
        std::string flag;
        std::filesystem::path path;
        OutputKind kind = OutputKind::Stream;
        bool output = false;
    };
    struct Writer {
        std::function<void()> finish;
        std::function<void()> commit;
    };
    std::vector<File> files_;
    std::vector<Writer> writers_;
};

}  // namespace fap
