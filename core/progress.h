// Progress bars for long work, on stderr. Library code never prints: a long-running function
// takes a ProgressCallback and calls it with the work done so far; the program decides whether
// a bar is shown (a Progress object) and where. Shown when stderr is a terminal, unless the
// process-wide mode says otherwise (--progress / --no-progress) or the command prints JSON.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace tetrast {

// Called with the units done so far (monotonic, at most `total`) and the total. Calls may
// come from worker threads, concurrently.
using ProgressCallback = std::function<void(size_t done, size_t total)>;

enum class ProgressMode { Auto, Always, Never };
void setProgressMode(ProgressMode m);
ProgressMode progressMode();
// Whether a bar is shown: Always → yes, Never → no, Auto → stderr is a terminal and the
// command does not print JSON (`json`).
bool progressWanted(bool json = false);

// One bar line (no carriage return): "LABEL [######------]  42%  3.1 s, ETA 4.3 s".
// The ETA extrapolates the elapsed time linearly; "ETA --" before the first unit is done.
std::string formatProgress(std::string_view label, size_t done, size_t total, double elapsedSeconds,
                           int barWidth = 24);
// Seconds as "4.3 s", "2:05" (minutes) or "1:02:05" (hours).
std::string formatDuration(double seconds);

// A bar on stderr, redrawn at most every 100 ms; finished with a newline when destroyed.
// Disabled (the default for a constructor without `enabled`: progressWanted()), it prints
// nothing and costs an atomic add per call.
class Progress {
  public:
    Progress(const char* label, size_t total);
    Progress(const char* label, size_t total, bool enabled);
    ~Progress();
    void add(size_t n);                      // thread safe
    void update(size_t done, size_t total);  // thread safe; sets both
    ProgressCallback callback();             // update(done, total) as a callback
    bool enabled() const;
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

  private:
    void draw(size_t done, bool final);
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace tetrast
