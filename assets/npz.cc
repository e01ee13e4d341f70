#include "assets/npz.h"

#include <fmt/format.h>
#include <zip.h>

#include <algorithm>
#include <memory>

#include "assets/error.h"
#include "assets/npy.h"

namespace gd::assets {
namespace {

struct ArchiveCloser {
  void operator()(zip_t* archive) const { zip_discard(archive); }
};
using ArchivePtr = std::unique_ptr<zip_t, ArchiveCloser>;

struct FileCloser {
  void operator()(zip_file_t* file) const { zip_fclose(file); }
};

std::string ZipError(int code) {
  zip_error_t error;
  zip_error_init_with_code(&error, code);
  std::string text = zip_error_strerror(&error);
  zip_error_fini(&error);
  return text;
}

ArchivePtr OpenForReading(const std::filesystem::path& path) {
  int code = 0;
  ArchivePtr archive(zip_open(path.c_str(), ZIP_RDONLY, &code));
  if (!archive) {
    throw InputError(
        fmt::format("{}: cannot open as an .npz (zip) archive: {}", path.string(), ZipError(code)));
  }
  return archive;
}

std::string KeyOf(const std::string& member) {
  constexpr std::string_view kSuffix = ".npy";
  return member.size() > kSuffix.size() &&
                 member.compare(member.size() - kSuffix.size(), kSuffix.size(), kSuffix) == 0
             ? member.substr(0, member.size() - kSuffix.size())
             : member;
}

std::string ReadMember(zip_t* archive, zip_uint64_t index, const std::filesystem::path& path,
                       const std::string& member) {
  zip_stat_t stat;
  zip_stat_init(&stat);
  if (zip_stat_index(archive, index, 0, &stat) != 0 || !(stat.valid & ZIP_STAT_SIZE)) {
    throw InputError(
        fmt::format("{}: member '{}': no size: {}", path.string(), member, zip_strerror(archive)));
  }
  // The declared size is allocated below: it must be one the member's
  // compressed bytes can hold (deflate expands at most 1032:1) and under the
  // ceiling, so that a lying directory cannot ask for terabytes.
  const bool has_comp_size = stat.valid & ZIP_STAT_COMP_SIZE;
  zip_uint64_t most = kMaxNpzMemberBytes;
  if (has_comp_size) {
    const bool stored = (stat.valid & ZIP_STAT_COMP_METHOD) && stat.comp_method == ZIP_CM_STORE;
    most = std::min<zip_uint64_t>(most, stored ? stat.comp_size : 1032 * stat.comp_size + 1024);
  }
  if (stat.size > most) {
    throw InputError(fmt::format(
        "{}: member '{}': declares {} bytes; expected at most {} (from {} compressed bytes and "
        "the ceiling of {} per member)",
        path.string(), member, stat.size, most,
        has_comp_size ? std::to_string(stat.comp_size) : "unknown", kMaxNpzMemberBytes));
  }
  std::unique_ptr<zip_file_t, FileCloser> file(zip_fopen_index(archive, index, 0));
  if (!file) {
    throw InputError(fmt::format("{}: member '{}': cannot open: {}", path.string(), member,
                                 zip_strerror(archive)));
  }
  std::string bytes(stat.size, '\0');
  const zip_int64_t read = zip_fread(file.get(), bytes.data(), stat.size);
  if (read < 0 || static_cast<zip_uint64_t>(read) != stat.size) {
    throw InputError(fmt::format("{}: member '{}': read {} of {} bytes: {}", path.string(), member,
                                 read, stat.size, zip_file_strerror(file.get())));
  }
  return bytes;
}

}  // namespace

std::map<std::string, NdArray> ReadNpz(const std::filesystem::path& path) {
  const ArchivePtr archive = OpenForReading(path);
  std::map<std::string, NdArray> arrays;
  const zip_int64_t n = zip_get_num_entries(archive.get(), 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* name = zip_get_name(archive.get(), static_cast<zip_uint64_t>(i), 0);
    if (name == nullptr) continue;
    const std::string member = name;
    if (!member.empty() && member.back() == '/') continue;  // a folder entry
    const std::string bytes = ReadMember(archive.get(), static_cast<zip_uint64_t>(i), path, member);
    arrays[KeyOf(member)] = ParseNpy(bytes, fmt::format("{}: member '{}'", path.string(), member));
  }
  return arrays;
}

NdArray ReadNpzArray(const std::filesystem::path& path, const std::string& key) {
  const ArchivePtr archive = OpenForReading(path);
  const std::string member = key + ".npy";
  const zip_int64_t index = zip_name_locate(archive.get(), member.c_str(), 0);
  if (index < 0) {
    std::string keys;
    const zip_int64_t n = zip_get_num_entries(archive.get(), 0);
    for (zip_int64_t i = 0; i < n; ++i) {
      if (const char* name = zip_get_name(archive.get(), static_cast<zip_uint64_t>(i), 0))
        keys += fmt::format("{}'{}'", keys.empty() ? "" : ", ", KeyOf(name));
    }
    throw InputError(fmt::format("{}: no array '{}' (the archive has {})", path.string(), key,
                                 keys.empty() ? std::string("none") : keys));
  }
  const std::string bytes =
      ReadMember(archive.get(), static_cast<zip_uint64_t>(index), path, member);
  return ParseNpy(bytes, fmt::format("{}: member '{}'", path.string(), member));
}

void WriteNpz(const std::filesystem::path& path,
              const std::vector<std::pair<std::string, std::string>>& npy_members, bool compress) {
  int code = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  if (archive == nullptr) {
    throw InputError(fmt::format("{}: cannot create: {}", path.string(), ZipError(code)));
  }
  auto fail = [&](const std::string& what) {
    const std::string message =
        fmt::format("{}: {}: {}", path.string(), what, zip_strerror(archive));
    zip_discard(archive);
    throw InputError(message);
  };
  for (const auto& [key, bytes] : npy_members) {
    // libzip reads the buffers only at zip_close: they are the caller's, alive until then.
    zip_source_t* source = zip_source_buffer(archive, bytes.data(), bytes.size(), 0);
    if (source == nullptr) fail(fmt::format("member '{}.npy'", key));
    const zip_int64_t index =
        zip_file_add(archive, (key + ".npy").c_str(), source, ZIP_FL_OVERWRITE | ZIP_FL_ENC_UTF_8);
    if (index < 0) {
      zip_source_free(source);
      fail(fmt::format("member '{}.npy'", key));
    }
    if (zip_set_file_compression(archive, static_cast<zip_uint64_t>(index),
                                 compress ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0) != 0) {
      fail(fmt::format("member '{}.npy': compression", key));
    }
  }
  if (zip_close(archive) != 0) fail("writing");
}

}  // namespace gd::assets
