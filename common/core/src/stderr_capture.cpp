// SPDX-License-Identifier: MIT
#include "fap/stderr_capture.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>

namespace fap {

StderrCapture::StderrCapture() {
    std::cerr.flush();
    std::fflush(stderr);
    char name[] = "/tmp/fapcast-stderr-XXXXXX";
    file_ = ::mkstemp(name);
    if (file_ < 0) {
        return;
    }
    ::unlink(name);
    saved_ = ::dup(STDERR_FILENO);
    if (saved_ < 0 || ::dup2(file_, STDERR_FILENO) < 0) {
        if (saved_ >= 0) {
            ::close(saved_);
            saved_ = -1;
        }
        ::close(file_);
        file_ = -1;
    }
}

StderrCapture::~StderrCapture() { (void)text(); }

std::string StderrCapture::text() {
    if (file_ < 0) {
        return text_;
    }
    std::cerr.flush();
    std::fflush(stderr);
    ::dup2(saved_, STDERR_FILENO);
    ::close(saved_);
    saved_ = -1;
    char buf[4096];
    if (::lseek(file_, 0, SEEK_SET) == 0) {
        ssize_t n = 0;
        while ((n = ::read(file_, buf, sizeof buf)) > 0 && text_.size() < (1U << 20U)) {
            text_.append(buf, static_cast<std::size_t>(n));
        }
    }
    ::close(file_);
    file_ = -1;
    return text_;
}

std::string first_line(const std::string& text) {
    std::size_t start = 0;
    while (start < text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string::npos) {
            end = text.size();
        }
        const std::string line = text.substr(start, end - start);
        if (line.find_first_not_of(" \t\r") != std::string::npos) {
            return line;
        }
        start = end + 1;
    }
    return {};
}

}  // namespace fap
