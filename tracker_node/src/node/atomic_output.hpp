// SPDX-License-Identifier: MIT
// Output files written under a temporary name and renamed into place only when complete.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace tracker::node {

/// A temporary sibling of `final_path` that keeps its extension (codecs pick the container
/// from it): "out/o.mp4" -> "out/o.partial-<pid>.mp4". Removed by the destructor unless
/// commit() moved it onto the final name, so a failed run leaves nothing under that name.
class AtomicOutput {
public:
    explicit AtomicOutput(std::filesystem::path final_path);
    ~AtomicOutput();
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;

    [[nodiscard]] const std::filesystem::path& temp_path() const { return temp_; }
    [[nodiscard]] const std::filesystem::path& final_path() const { return final_; }
    /// Renames the temporary file onto the final name. Throws fap::InputError naming both.
    void commit();

private:
    std::filesystem::path final_;
    std::filesystem::path temp_;
    bool committed_ = false;
};

/// A text file written through an AtomicOutput. Throws fap::InputError naming the file when it
/// cannot be created or written.
class AtomicTextFile {
public:
    explicit AtomicTextFile(std::filesystem::path final_path);
    [[nodiscard]] std::ofstream& stream() { return out_; }
    /// Flushes, checks for write errors, closes and renames.
    void commit();

private:
    AtomicOutput file_;
    std::ofstream out_;
};

/// Throws fap::InputError naming `path` when its folder does not exist (checked before a long run).
void require_output_folder(const std::filesystem::path& path);

/// Writes `text` to `path` atomically (temp file, then rename).
void write_text_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace tracker::node
