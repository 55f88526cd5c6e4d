// SPDX-License-Identifier: MIT
// A folder of one test's own: empty when the test starts, removed (with everything in it) when
// it ends, named after the test and the process so parallel ctest runs never share one.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

namespace fap::testing {

class TempFolder {
public:
    /// <tmp>/fapcast_<tag>_<suite>.<test>_<pid>, created empty.
    explicit TempFolder(std::string_view tag = "test") {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = "fapcast_" + std::string(tag) + "_";
        if (info != nullptr) {
            name += std::string(info->test_suite_name()) + "." + info->name() + "_";
        }
        name += std::to_string(::getpid());
        for (char& c : name) {
            if (c == '/') {
                c = '_';  // parameterised tests' names hold slashes
            }
        }
        path_ = std::filesystem::temp_directory_path() / name;
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~TempFolder() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    TempFolder(const TempFolder&) = delete;
    TempFolder& operator=(const TempFolder&) = delete;

    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    [[nodiscard]] std::filesystem::path operator/(std::string_view name) const {
        return path_ / name;
    }

private:
    std::filesystem::path path_;
};

/// A gtest fixture whose dir_ is its test's own TempFolder (made before SetUp, removed after
/// TearDown).
class TempFolderTest : public ::testing::Test {
protected:
    explicit TempFolderTest(std::string_view tag = "test") : folder_(tag), dir_(folder_.path()) {}

private:
    TempFolder folder_;

protected:
    const std::filesystem::path dir_;
};

}  // namespace fap::testing
