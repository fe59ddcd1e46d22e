#include "core/file_output.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace tetrast {
namespace {

namespace fs = std::filesystem;

fs::path tmpFolder() {
    const fs::path d = fs::temp_directory_path() / "tetrast_core_tests" / "file_output";
    fs::create_directories(d);
    return d;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(FileOutput, ReplacesTheFileAndLeavesNoTemporary) {
    const fs::path d = tmpFolder() / "replace";
    fs::remove_all(d);
    fs::create_directories(d);
    const fs::path f = d / "out.txt";
    std::ofstream(f) << "old content that is longer";
    writeFileAtomically(f, std::string_view("new"));
    EXPECT_EQ(slurp(f), "new");
    EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1);
    // A plain create's mode: 0666 less the umask.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    EXPECT_EQ(static_cast<unsigned>(fs::status(f).permissions()) & 0777u, 0666u & ~mask);
}

TEST(FileOutput, AFailingProducerLeavesTheOldFileIntact) {
    // The content is produced before the target is touched: an input named as the output is
    // read whole first, and a failure on the way keeps it.
    const fs::path f = tmpFolder() / "keep.txt";
    std::ofstream(f) << "input";
    EXPECT_THROW(writeFileAtomically(f,
                                     [&](std::string& out) {
                                         out = slurp(f) + "+";
                                         throw InputError("producer failed");
                                     }),
                 InputError);
    EXPECT_EQ(slurp(f), "input");
    writeFileAtomically(f, [&](std::string& out) { out = slurp(f) + " converted"; });
    EXPECT_EQ(slurp(f), "input converted");
}

TEST(FileOutput, FullDeviceAndMissingFolderAreReported) {
    if (fs::exists("/dev/full")) {
        try {
            writeFileAtomically("/dev/full", std::string_view("x"));
            FAIL() << "writing to /dev/full reported success";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos);
            EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos)
                << e.what();
        }
    }
    EXPECT_THROW(
        writeFileAtomically(tmpFolder() / "no" / "such" / "dir.txt", std::string_view("x")),
        InputError);
    EXPECT_THROW(writeFileAtomically(tmpFolder(), std::string_view("x")), InputError);
}

TEST(FileOutput, ASymlinkIsFollowedAndKept) {
    const fs::path d = tmpFolder();
    const fs::path target = d / "target.txt", link = d / "link.txt";
    fs::remove(link);
    std::ofstream(target) << "a";
    fs::create_symlink(target, link);
    writeFileAtomically(link, std::string_view("b"));
    EXPECT_TRUE(fs::is_symlink(link));
    EXPECT_EQ(slurp(target), "b");
}

}  // namespace
}  // namespace tetrast
