// SPDX-License-Identifier: MIT
// Outputs that appear under their final name only when complete: write a temporary, then rename.
#pragma once

#include <filesystem>
#include <fstream>
#include <ostream>
#include <string_view>

namespace fap {

/// A temporary sibling of `target` for one output (a file or a folder) and the rename that puts
/// it in place. The temporary lies in the target's folder (so the rename never crosses a file
/// system) and keeps the extension, since codecs and image writers pick the format from it:
/// "out/o.mp4" -> "out/o.partial-<pid>-<n>.mp4", with n unique within the process, so two runs
/// (or two outputs of one run) writing the same target never share a temporary.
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
    /// Throws InputError naming `target` when its folder does not exist.
    explicit AtomicOutput(std::filesystem::path target);
    ~AtomicOutput();
    AtomicOutput(AtomicOutput&& other) noexcept;
    AtomicOutput& operator=(AtomicOutput&&) = delete;
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    [[nodiscard]] const std::filesystem::path& temp_path() const { return temp_; }
    [[nodiscard]] const std::filesystem::path& target() const { return target_; }

    /// Renames the temporary onto the target, replacing a file of that name. Throws InputError
    /// naming the target and the reason (e.g. the writer created nothing). Call it once.
    void commit();
    /// Removes the temporary (file or folder) now; never throws. Nothing is renamed afterwards.
    void abort() noexcept;

private:
    std::filesystem::path target_;
    std::filesystem::path temp_;
    bool open_ = true;  ///< false once committed, aborted or moved from
};

/// A file written through an ofstream under an AtomicOutput's temporary name.
///
///     fap::AtomicFile csv(path);
///     csv.stream() << header << '\n';
///     csv.commit();  // flush, check, close, check, rename
class AtomicFile {
public:
    /// Creates the temporary for `target`. Throws InputError naming `target` when its folder does
    /// not exist or the temporary cannot be created.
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

}  // namespace fap
