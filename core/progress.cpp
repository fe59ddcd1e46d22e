#include "core/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>

namespace tetrast {

namespace {
std::atomic<ProgressMode> gMode{ProgressMode::Auto};
}

void setProgressMode(ProgressMode m) { gMode = m; }
ProgressMode progressMode() { return gMode; }

bool progressWanted(bool json) {
    switch (gMode.load()) {
        case ProgressMode::Always:
            return true;
        case ProgressMode::Never:
            return false;
        case ProgressMode::Auto:
            break;
    }
    return !json && isatty(STDERR_FILENO) != 0;
}

std::string formatDuration(double seconds) {
    if (!(seconds >= 0) || !std::isfinite(seconds)) return "--";
    if (seconds < 60) return fmt::format("{:.1f} s", seconds);
    const auto s = static_cast<long long>(std::llround(seconds));
    if (s < 3600) return fmt::format("{}:{:02}", s / 60, s % 60);
    return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
}

std::string formatProgress(std::string_view label, size_t done, size_t total, double elapsedSeconds,
                           int barWidth) {
    const double frac =
        total == 0 ? 1.0 : std::min(1.0, static_cast<double>(done) / static_cast<double>(total));
    const int width = std::max(barWidth, 1);
    const int filled = static_cast<int>(frac * width);
    const int pct = static_cast<int>(frac * 100.0);
    std::string eta = "--";
    if (done >= total)
        eta = formatDuration(0);
    else if (done > 0)
        eta = formatDuration(elapsedSeconds * static_cast<double>(total - done) /
                             static_cast<double>(done));
    return fmt::format("{} [{}{}] {:3}%  {}, ETA {}", label, std::string(size_t(filled), '#'),
                       std::string(size_t(width - filled), '-'), pct,
                       formatDuration(elapsedSeconds), eta);
}

struct Progress::Impl {
    std::string label;
    std::atomic<size_t> total{0};
    std::atomic<size_t> done{0};
    bool enabled = false;
    std::mutex m;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point last{};
    bool drawn = false;
};

Progress::Progress(const char* label, size_t total)
    : Progress(label, total, progressWanted(false)) {}

Progress::Progress(const char* label, size_t total, bool enabled)
    : impl_(std::make_unique<Impl>()) {
    impl_->label = label ? label : "";
    impl_->total = total;
    impl_->enabled = enabled && !impl_->label.empty();
}

Progress::~Progress() {
    if (impl_->enabled && impl_->drawn) {
        draw(impl_->done, true);
        std::fputc('\n', stderr);
    }
}

bool Progress::enabled() const { return impl_->enabled; }

void Progress::add(size_t n) {
    const size_t d = impl_->done += n;
    if (impl_->enabled) draw(d, false);
}

void Progress::update(size_t done, size_t total) {
    impl_->total = total;
    // Monotonic even when calls from several threads arrive out of order.
    size_t cur = impl_->done.load();
    while (cur < done && !impl_->done.compare_exchange_weak(cur, done)) {
    }
    if (impl_->enabled) draw(impl_->done, false);
}

ProgressCallback Progress::callback() {
    return [this](size_t done, size_t total) { update(done, total); };
}

void Progress::draw(size_t done, bool final) {
    std::lock_guard lock(impl_->m);
    const auto now = std::chrono::steady_clock::now();
    if (!final && impl_->drawn && now - impl_->last < std::chrono::milliseconds(100)) return;
    impl_->last = now;
    impl_->drawn = true;
    const double elapsed = std::chrono::duration<double>(now - impl_->start).count();
    // \r and clear to the end of the line: a shorter line leaves no residue.
    std::fprintf(stderr, "\r%s\033[K",
                 formatProgress(impl_->label, done, impl_->total, elapsed).c_str());
    std::fflush(stderr);
}

}  // namespace tetrast
