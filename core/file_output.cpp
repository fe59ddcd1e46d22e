#include "core/file_output.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/error.h"

namespace tetrast {

namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const char* what, int err) {
    throw InputError(FileLoc{path.string()},
                     std::string("cannot write file: ") + what + ": " + std::strerror(err));
}

// Writes all bytes to fd; returns 0 or the errno of the failing call.
int writeAll(int fd, std::string_view bytes) {
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            return errno;
        }
        if (n == 0) return EIO;
        done += static_cast<size_t>(n);
    }
    return 0;
}

// fsync, where the file kind has one: devices, pipes and terminals answer EINVAL/ENOTSUP.
int syncFile(int fd) {
    if (::fsync(fd) == 0) return 0;
    return (errno == EINVAL || errno == ENOTSUP || errno == EROFS) ? 0 : errno;
}

// The steps after open: write everything, fsync, optionally chmod, close. Returns 0, or the
// errno of the first step that failed with its name in `what`.
int finishFile(int fd, std::string_view bytes, bool setCreateMode, const char*& what) {
    int err = writeAll(fd, bytes);
    what = "write";
    if (err == 0) {
        err = syncFile(fd);
        what = "fsync";
    }
    if (err == 0 && setCreateMode) {
        // mkostemp creates 0600; give the file the mode a plain create would (0666 & ~umask).
        const mode_t mask = ::umask(0);
        ::umask(mask);
        if (::fchmod(fd, 0666 & ~mask) != 0) err = errno;
        what = "chmod";
    }
    if (::close(fd) != 0 && err == 0) {
        err = errno;
        what = "close";
    }
    return err;
}

void writeInPlace(const std::filesystem::path& path, std::string_view bytes) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) fail(path, "open", errno);
    const char* what = "";
    if (const int err = finishFile(fd, bytes, false, what); err != 0) fail(path, what, err);
}

void writeViaTemporary(const std::filesystem::path& path, std::string_view bytes) {
    const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
    std::string name = ".";
    name.append(path.filename().string()).append(".tmp-XXXXXX");
    std::string tmp = (dir / name).string();
    const int fd = ::mkostemp(tmp.data(), O_CLOEXEC);
    if (fd < 0) fail(path, "creating a temporary file in its folder", errno);
    const char* what = "";
    int err = finishFile(fd, bytes, true, what);
    if (err == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) {
        err = errno;
        what = "rename";
    }
    if (err != 0) {
        std::remove(tmp.c_str());
        fail(path, what, err);
    }
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& given, std::string_view bytes) {
    // A symbolic link is followed: the file it names is replaced, the link stays.
    std::error_code ec;
    std::filesystem::path path = given;
    if (std::filesystem::is_symlink(given, ec)) {
        const std::filesystem::path target = std::filesystem::canonical(given, ec);
        if (!ec) path = target;
    }
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
        if (S_ISDIR(st.st_mode))
            throw InputError(FileLoc{path.string()},
                             "cannot write file: it is a directory (expected a file name)");
        writeInPlace(path, bytes);
        return;
    }
    writeViaTemporary(path, bytes);
}

void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::string& out)>& produce) {
    std::string bytes;
    produce(bytes);
    writeFileAtomically(path, bytes);
}

}  // namespace tetrast
