// SPDX-License-Identifier: MIT
// Outputs that appear under their final name only when complete: write a temporary, then rename.
#pragma once

#include <filesystem>
#include <fstream>
#include <ostream>
#include <string_view>

namespace fap {

/// What an output is, which decides what its name may already be when the run starts.
///  - Stream: a file written front to back through a stream (an AtomicFile: JSON, CSV, .fap). A
///    character device or a FIFO under its name (/dev/null, /dev/stdout, a named pipe) is
///    written through, never replaced.
///  - File: a regular file written by another library (a video, an image). It must be a new name
///    or a regular file: a device or a FIFO is refused (the library needs a file to seek in,
///    and the result is renamed into place).
///  - Folder: a folder of files (a frame sequence); an existing folder is the writer's to judge.
/// For every kind: a name that is a symbolic link is written through to what the link points to
/// (the link stays a link, its target is replaced), a folder under a Stream or File name, a
/// block device or a socket is refused, and the folder the output goes in must exist and be
/// writable.
enum class OutputKind { Stream, File, Folder };

/// Throws InputError naming `target` when it cannot be written as a `kind` output (see
/// OutputKind): its folder is missing or not writable, or its name is taken by something it
/// would not replace. Checks only; creates nothing. What AtomicOutput's constructor checks.
void check_output(const std::filesystem::path& target, OutputKind kind = OutputKind::File);

/// True when `path` (through its links) is a character device or a FIFO: a stream, written
/// through in place rather than replaced.
[[nodiscard]] bool is_stream_file(const std::filesystem::path& path);

/// A temporary sibling of `target` for one output (a file or a folder) and the rename that puts
/// it in place. The temporary lies in the target's folder (so the rename never crosses a file
/// system) and keeps the extension, since codecs and image writers pick the format from it:
/// "out/o.mp4" -> "out/o.partial-<pid>-<n>.mp4", with n unique within the process, so two runs
/// (or two outputs of one run) writing the same target never share a temporary. A target that is
/// a symbolic link has its temporary beside the file the link points to, which the rename
/// replaces. A Stream target that is a character device or a FIFO has no temporary: temp_path()
/// is the target itself, commit() renames nothing and abort() removes nothing.
///
/// Whoever writes the output writes to temp_path(): an AtomicFile's stream, or another library
/// (OpenCV VideoWriter, cv::imwrite, tinygltf, a folder of frames). Destroyed or abort()ed
/// before commit(), it removes the temporary, so a failed run leaves nothing under either name.
///
///     fap::AtomicOutput video(path);
///     cv::VideoWriter writer(video.temp_path().string(), ...);
///     ...; writer.release();
///     video.commit();
class AtomicOutput {
public:
    /// Throws InputError naming `target` when check_output(target, kind) fails.
    explicit AtomicOutput(std::filesystem::path target, OutputKind kind = OutputKind::File);
    ~AtomicOutput();
    AtomicOutput(AtomicOutput&& other) noexcept;
    AtomicOutput& operator=(AtomicOutput&&) = delete;
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    [[nodiscard]] const std::filesystem::path& temp_path() const { return temp_; }
    [[nodiscard]] const std::filesystem::path& target() const { return target_; }
    /// True when the target is a character device or a FIFO written in place (no temporary).
    [[nodiscard]] bool writes_through() const { return through_; }

    /// Renames the temporary onto the target, replacing a regular file of that name. Throws
    /// InputError naming the target and the reason (e.g. the writer created nothing). Call it once.
    void commit();
    /// Removes the temporary (file or folder) now; never throws. Nothing is renamed afterwards.
    void abort() noexcept;

private:
    std::filesystem::path target_;  ///< the name given, for messages
    std::filesystem::path dest_;    ///< what the rename replaces: the target through its links
    std::filesystem::path temp_;
    bool through_ = false;  ///< a character device or a FIFO, written in place
    bool open_ = true;      ///< false once committed, aborted or moved from
};

/// A file written through an ofstream under an AtomicOutput's temporary name (or, for a
/// character device or a FIFO such as /dev/null or /dev/stdout, straight into it).
///
///     fap::AtomicFile csv(path);
///     csv.stream() << header << '\n';
///     csv.commit();  // flush, check, close, check, rename
class AtomicFile {
public:
    /// Creates the temporary for `target` (a Stream output). Throws InputError naming `target`
    /// when check_output refuses it or the temporary cannot be created.
    explicit AtomicFile(std::filesystem::path target);
    /// Opens `output`'s temporary as the file (for callers that need the name first).
    explicit AtomicFile(AtomicOutput output);

    [[nodiscard]] std::ostream& stream() { return out_; }
    [[nodiscard]] const std::filesystem::path& target() const { return output_.target(); }
    [[nodiscard]] const std::filesystem::path& temp_path() const { return output_.temp_path(); }

    /// Flushes and closes the stream, then renames. Throws InputError naming the target when any
    /// write failed (disk full, I/O error), so a short file is never put in place.
    void commit();
    /// The first half of commit(): flush, close and check, without the rename (so that several
    /// outputs can all be complete before any appears). commit() then only renames.
    void finish();
    /// Closes and removes the temporary; never throws.
    void abort() noexcept;

private:
    AtomicOutput output_;
    std::ofstream out_;
};

/// Writes `contents` (bytes, as they are) to `target` through an AtomicFile.
/// Throws InputError naming `target` when it cannot be written.
void write_file_atomically(const std::filesystem::path& target, std::string_view contents);

/// Throws InputError naming `target` when its folder does not exist (to fail before a long run
/// rather than at the end).
void require_output_folder(const std::filesystem::path& target);

/// Flushes standard output (std::cout and C's stdout) and throws InputError ("cannot write to
/// standard output: ...") when any write to it failed, e.g. `> /dev/full` or a closed pipe: a
/// program whose result is what it prints must not exit 0 having printed nothing.
void flush_standard_output();

}  // namespace fap
