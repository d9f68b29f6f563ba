// SPDX-License-Identifier: Apache-2.0
// Hostile inputs and outputs through the real tools (docs/reliability.md): names that are not
// UTF-8, pipes and endless inputs, requests beyond the memory limit, outputs that are standard
// output, FIFOs, symbolic links or an input, all-or-nothing output sets, signals, and the
// --json-errors schema. Every special file is made in the test's own scratch folder; no test
// points a tool at a real /dev node.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <probe/image_io.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli_runner.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using probe::test::run;
using probe::test::scratchDir;
using probe::test::slurp;
using probe::test::tool;

const std::string kData = PROBE_TEST_DATA_DIR;

std::string q(const std::string& s) { return "'" + s + "'"; }

// Leftover temporaries (*.tmp) under `dir`; tolerant of files that vanish while it looks.
std::vector<std::string> temporaries(const std::string& dir) {
    std::vector<std::string> out;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec))
        if (it->path().extension() == ".tmp") out.push_back(it->path().string());
    return out;
}

void copyTree(const std::vector<std::string>& names, const std::string& dir) {
    for (const std::string& n : names) fs::copy_file(kData + "/" + n, dir + "/" + n);
}

bool isFifo(const std::string& path) {
    struct stat st {};
    return ::lstat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}

// ---------------------------------------------------------------------------------------------
// Names that are not UTF-8

TEST(HostileNames, Latin1InputNameIsEscapedInTheDocument) {
    const std::string dir = scratchDir("hostile_latin1");
    const std::string in = dir + "/caf\xe9.exr";
    fs::copy_file(kData + "/sky_sun_latlong.exr", in);
    auto r = run(tool("shproject") + " " + q(in));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    nlohmann::json j = nlohmann::json::parse(r.out);  // valid UTF-8 JSON
    EXPECT_EQ(j["input"]["path"].get<std::string>(), dir + "/caf\\xe9.exr");
    EXPECT_TRUE(temporaries(dir).empty());
}

TEST(HostileNames, JsonErrorsEscapeBytesControlsAndBackslashes) {
    const std::string dir = scratchDir("hostile_json_errors");
    const std::string missing = dir + "/x\xe9\n\\y.exr";
    auto r = run(tool("shproject") + " --json-errors " + q(missing));
    EXPECT_EQ(r.exit_code, 2);
    ASSERT_EQ(probe::test::lineCount(r.err), 1) << r.err;
    nlohmann::json j = nlohmann::json::parse(r.err);
    EXPECT_EQ(j["level"], "error");
    EXPECT_EQ(j["code"], 2);
    EXPECT_EQ(j["tool"], "shproject");
    EXPECT_EQ(j["path"].get<std::string>(), dir + "/x\\xe9\\x0a\\\\y.exr");
    EXPECT_EQ(j["message"], "no such file");
    // The terminal form: the same escaped name, on one line.
    auto t = run(tool("shproject") + " " + q(missing));
    EXPECT_EQ(t.err, "shproject: error: " + dir + "/x\\xe9\\x0a\\\\y.exr: no such file\n");
}

TEST(HostileNames, WarningsShareTheErrorSchema) {
    const std::string dir = scratchDir("hostile_json_warning");
    // A map with negative pixels: shproject warns (and succeeds); a missing file: an error.
    probe::ExrImage img;
    img.width = 8;
    img.height = 4;
    img.channel_names = {"R", "G", "B"};
    img.data.assign(3, std::vector<float>(32, 1.0f));
    img.data[0][5] = -1.0f;
    ASSERT_TRUE(probe::writeExrAtomic(dir + "/neg.exr", img));
    auto r = run(tool("shproject") + " --json-errors " + q(dir + "/neg.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto e = run(tool("shproject") + " --json-errors " + q(dir + "/missing.exr"));
    ASSERT_EQ(e.exit_code, 2);
    std::vector<nlohmann::json> lines;
    for (const std::string* s : {&r.err, &e.err}) {
        std::istringstream in(*s);
        for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
    }
    ASSERT_EQ(lines.size(), 2u) << r.err << e.err;
    EXPECT_EQ(lines[0]["level"], "warning");
    EXPECT_EQ(lines[0]["code"], 0);
    EXPECT_EQ(lines[1]["level"], "error");
    EXPECT_EQ(lines[1]["code"], 2);
    for (const auto& j : lines) {
        std::vector<std::string> keys;
        for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
        std::sort(keys.begin(), keys.end());
        EXPECT_EQ(keys, (std::vector<std::string>{"code", "level", "message", "path", "tool"})) << j.dump();
    }
}

TEST(HostileNames, Latin1SceneNameBakesWithoutLeftovers) {
    const std::string dir = scratchDir("hostile_latin1_scene");
    copyTree({"ground_box.bin"}, dir);
    fs::copy_file(kData + "/ground_box_sun.gltf", dir + "/b\xe9.gltf");
    auto r = run(tool("shadowbake") + " " + q(dir + "/b\xe9.gltf") + " --size 16 -o " + q(dir + "/o"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    nlohmann::json j = nlohmann::json::parse(slurp(dir + "/o.json"));
    EXPECT_EQ(j["scene"].get<std::string>(), "b\\xe9.gltf");
    EXPECT_TRUE(temporaries(dir).empty());
    // A prefix that is not UTF-8 cannot be named in the sidecar: refused before anything is written.
    auto p = run(tool("shadowbake") + " " + q(dir + "/b\xe9.gltf") + " --size 16 -o " + q(dir + "/p\xe9"));
    EXPECT_EQ(p.exit_code, 1) << p.err;
    EXPECT_FALSE(fs::exists(dir + "/p\xe9.json"));
}

// ---------------------------------------------------------------------------------------------
// Pipes, devices and endless inputs

TEST(HostileInputs, PipesToImageReadersAreNotSeekable) {
    const std::string dir = scratchDir("hostile_pipe_in");
    ASSERT_EQ(::mkfifo((dir + "/f").c_str(), 0600), 0);
    // Nobody writes to the FIFO: a reader that opened it would block; the tools must refuse it
    // from what stat() says, without opening it.
    for (const std::string& cmd : {tool("shproject") + " " + q(dir + "/f"),
                                   tool("irradiance") + " " + q(dir + "/f") + " -o " + q(dir + "/o.exr"),
                                   tool("shadowbake") + " " + q(dir + "/f") + " -o " + q(dir + "/o")}) {
        auto r = run("timeout 20 " + cmd);
        EXPECT_EQ(r.exit_code, 2) << cmd;
        EXPECT_NE(r.err.find("not seekable: a pipe"), std::string::npos) << r.err;
    }
    EXPECT_EQ(probe::test::countFiles(dir), 1);
}

TEST(HostileInputs, EndlessAndEmptyStandardInput) {
    const std::string dir = scratchDir("hostile_stdin");
    auto r = run("yes | timeout 60 " + tool("irradiance") + " --sh - -o " + q(dir + "/o.exr"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("MiB"), std::string::npos) << r.err;
    auto e = run("printf '' | " + tool("irradiance") + " --sh - -o " + q(dir + "/o.exr"));
    EXPECT_EQ(e.exit_code, 2);
    EXPECT_NE(e.err.find("no input"), std::string::npos) << e.err;
    // A FIFO with a writer is read like a file.
    ASSERT_EQ(::mkfifo((dir + "/f").c_str(), 0600), 0);
    auto sh = run("timeout 60 " + tool("shproject") + " " + q(kData + "/sky_sun_latlong.exr") + " -o " + q(dir + "/f") +
                  " & timeout 60 " + tool("irradiance") + " --sh " + q(dir + "/f") + " -o " + q(dir + "/o.exr") +
                  "; s=$?; wait; exit $s");
    EXPECT_EQ(sh.exit_code, 0) << sh.err;
    EXPECT_TRUE(fs::exists(dir + "/o.exr"));
}

// ---------------------------------------------------------------------------------------------
// Memory

TEST(HostileMemory, OutputSizesBeyondTheLimitAreRefusedWithTheFigure) {
    const std::string dir = scratchDir("hostile_memory");
    const std::string cap = "ulimit -v 4000000; ";  // 3.8 GiB of address space
    const std::string env = q(kData + "/sky_sun_latlong.exr");
    auto a = run(cap + tool("irradiance") + " " + env + " --size 65536x32768 -o " + q(dir + "/a.exr"));
    EXPECT_EQ(a.exit_code, 1) << a.err;
    EXPECT_NE(a.err.find("--size 65536x32768 needs about 48.0 GiB"), std::string::npos) << a.err;
    auto f = run(cap + tool("irradiance") + " " + env + " --layout hcross --face 16384 -o " + q(dir + "/f.exr"));
    EXPECT_EQ(f.exit_code, 1) << f.err;
    EXPECT_NE(f.err.find("--face 16384 needs about"), std::string::npos) << f.err;
    auto s =
        run(cap + tool("shadowbake") + " " + q(kData + "/ground_box_sun.gltf") + " --size 32768 -o " + q(dir + "/s"));
    EXPECT_EQ(s.exit_code, 1) << s.err;
    EXPECT_NE(s.err.find("--size 32768 needs about"), std::string::npos) << s.err;
    EXPECT_EQ(probe::test::countFiles(dir), 0);
}

TEST(HostileMemory, AllocationFailureIsACleanExit) {
    // The estimate for 8192x4096 (768 MiB: the SH map and the EXR planes) passes an 850 MiB cap,
    // but the process needs about 180 MiB more (code, libraries, thread stacks and arenas): an
    // allocation fails, and the tool must say so (exit 2), not abort.
    const std::string dir = scratchDir("hostile_oom");
    auto r = run("ulimit -v 870400; " + tool("irradiance") + " " + q(kData + "/sky_sun_latlong.exr") +
                 " --size 8192x4096 --threads 2 -o " + q(dir + "/o.exr"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("out of memory"), std::string::npos) << r.err;
    EXPECT_EQ(probe::test::countFiles(dir), 0);
}

// One attribute of an EXR header: name, type, a little-endian int32 size (which may lie) and the value.
void appendExrAttribute(std::string& f, const std::string& name, const std::string& type, int32_t size,
                        const std::string& value) {
    f += name + '\0' + type + '\0';
    for (int k = 0; k < 4; ++k) f += char((uint32_t(size) >> (8 * k)) & 0xff);
    f += value;
}

TEST(HostileMemory, ExrAttributeClaimingHugeLengthIsRefused) {
    // A minimal scanline EXR header whose string attribute claims 2^31 - 16 bytes.
    const std::string dir = scratchDir("hostile_exr_attr");
    std::string f("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
    auto attr = [&](const std::string& name, const std::string& type, int32_t size, const std::string& value) {
        appendExrAttribute(f, name, type, size, value);
    };
    attr("comments", "string", 0x7ffffff0, std::string(64, 'a'));
    f += std::string(2000, '\0');
    std::ofstream(dir + "/bomb.exr", std::ios::binary) << f;
    auto r = run("ulimit -v 1048576; " + tool("shproject") + " " + q(dir + "/bomb.exr"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("claims 2147483632 bytes"), std::string::npos) << r.err;
}

// OpenEXR reads a channel list by its content and a fixed-size value by its type, not by the
// attribute's size: a list longer than its size made OpenEXR read the next attribute (here a
// string claiming 2^31 - 16 bytes) from bytes the header walk had skipped. Found by the exr fuzz
// target; the reproducers are in fuzz/corpus/exr.
TEST(HostileMemory, ExrChannelListLongerThanItsSizeIsRefused) {
    const std::string dir = scratchDir("hostile_exr_chlist");
    std::string f("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
    auto attr = [&](const std::string& name, const std::string& type, int32_t size, const std::string& value) {
        appendExrAttribute(f, name, type, size, value);
    };
    const std::string channel = std::string("R\0", 2) + std::string(16, '\x01');
    attr("channels", "chlist", 18, channel + channel + std::string(1, '\0'));  // 37 bytes of content
    attr("comments", "string", 0x7ffffff0, std::string(64, 'a'));
    f += std::string(2000, '\0');
    std::ofstream(dir + "/bomb.exr", std::ios::binary) << f;
    auto r = run("ulimit -v 1048576; " + tool("shproject") + " " + q(dir + "/bomb.exr"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("'channels': its content is longer than its size of 18 bytes"), std::string::npos) << r.err;
    // the same with a fixed-size type (a box2i is read as 16 bytes whatever its size says)
    f.assign("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
    attr("channels", "chlist", 19, channel + std::string(1, '\0'));
    attr("displayWindow", "box2i", 0, "");
    attr("comments", "string", 0x7ffffff0, std::string(64, 'a'));
    f += std::string(2000, '\0');
    std::ofstream(dir + "/box.exr", std::ios::binary) << f;
    r = run("ulimit -v 1048576; " + tool("shproject") + " " + q(dir + "/box.exr"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("'displayWindow': a box2i of 0 bytes (it has 16)"), std::string::npos) << r.err;
    // and a string vector whose string claims more than the attribute holds
    f.assign("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
    attr("channels", "chlist", 19, channel + std::string(1, '\0'));
    attr("multiView", "stringvector", 8,
         std::string("\xf0\xff\xff\x7f"
                     "abcd",
                     8));
    f += std::string(2000, '\0');
    std::ofstream(dir + "/views.exr", std::ios::binary) << f;
    r = run("ulimit -v 1048576; " + tool("shproject") + " " + q(dir + "/views.exr"));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("'multiView': a string of 2147483632 bytes in 4 left"), std::string::npos) << r.err;
}

// ---------------------------------------------------------------------------------------------
// Outputs

TEST(HostileOutputs, DashIsStandardOutputEverywhere) {
    const std::string dir = scratchDir("hostile_dash");
    auto i = run("cd " + q(dir) + " && " + tool("irradiance") + " " + q(kData + "/sky_sun_latlong.exr") +
                 " --size 8x4 -o -");
    ASSERT_EQ(i.exit_code, 0) << i.err;
    EXPECT_EQ(i.out.substr(0, 4), std::string("\x76\x2f\x31\x01", 4));
    auto s = run("cd " + q(dir) + " && " + tool("shproject") + " " + q(kData + "/sky_sun_latlong.exr") + " -o -");
    ASSERT_EQ(s.exit_code, 0) << s.err;
    EXPECT_FALSE(nlohmann::json::parse(s.out).is_discarded());
    EXPECT_EQ(probe::test::countFiles(dir), 0);  // no file called "-"
}

TEST(HostileOutputs, FifoTargetIsWrittenDirectly) {
    const std::string dir = scratchDir("hostile_fifo_out");
    const std::string fifo = dir + "/f";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    auto r = run("timeout 30 cat " + q(fifo) + " > " + q(dir + "/got.json") + " & timeout 30 " + tool("shproject") +
                 " " + q(kData + "/sky_sun_latlong.exr") + " -o " + q(fifo) + "; s=$?; wait; exit $s");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(isFifo(fifo));  // not replaced by a regular file
    EXPECT_FALSE(nlohmann::json::parse(slurp(dir + "/got.json")).is_discarded());
    EXPECT_TRUE(temporaries(dir).empty());
}

TEST(HostileOutputs, FailingStreamLeavesTheRegularOutputsUntouched) {
    // The reader of the FIFO takes one byte and goes away: the EXR (1024x512, megabytes, more
    // than a pipe holds) fails with EPIPE, exit 4, and the report that would be renamed is not
    // written.
    const std::string dir = scratchDir("hostile_fifo_fail");
    const std::string fifo = dir + "/f.exr";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    auto r = run("timeout 30 head -c 1 " + q(fifo) + " > " + q(dir + "/../hostile_fifo_fail.head") + " & timeout 60 " +
                 tool("irradiance") + " " + q(kData + "/sky_sun_latlong.exr") +
                 " --compare --prefilter 4 --size 1024x512 -o " + q(fifo) + " --report " + q(dir + "/r.json") +
                 "; s=$?; wait; exit $s");
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/r.json"));
    EXPECT_TRUE(isFifo(fifo));
    EXPECT_TRUE(temporaries(dir).empty());
}

TEST(HostileOutputs, SymlinkTargetIsReplacedAndTheLinkKept) {
    const std::string dir = scratchDir("hostile_symlink");
    fs::create_directories(dir + "/real");
    std::ofstream(dir + "/real/t.json") << "old";
    fs::create_symlink("real/t.json", dir + "/link.json");
    fs::create_symlink("real/new.d", dir + "/dangling.d");  // a link to a file that does not exist yet
    copyTree({"ground_box_sun.gltf", "ground_box.bin"}, dir);
    auto r = run(tool("shproject") + " " + q(kData + "/sky_sun_latlong.exr") + " -o " + q(dir + "/link.json"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::is_symlink(dir + "/link.json"));
    EXPECT_EQ(fs::read_symlink(dir + "/link.json"), fs::path("real/t.json"));
    EXPECT_FALSE(nlohmann::json::parse(slurp(dir + "/real/t.json")).is_discarded());
    auto d = run(tool("shadowbake") + " " + q(dir + "/ground_box_sun.gltf") + " --size 8 -o " + q(dir + "/o") +
                 " --depfile " + q(dir + "/dangling.d"));
    ASSERT_EQ(d.exit_code, 0) << d.err;
    EXPECT_TRUE(fs::is_symlink(dir + "/dangling.d"));
    EXPECT_NE(slurp(dir + "/real/new.d").find("o.json:"), std::string::npos);
    EXPECT_TRUE(temporaries(dir).empty());
}

TEST(HostileOutputs, DirectoryTargetIsAnOutputError) {
    const std::string dir = scratchDir("hostile_dir_out");
    fs::create_directories(dir + "/d.json");
    auto r = run(tool("shproject") + " " + q(kData + "/sky_sun_latlong.exr") + " -o " + q(dir + "/d.json"));
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_directory(dir + "/d.json"));
}

TEST(HostileOutputs, OutputThatIsAnInputIsRefused) {
    const std::string dir = scratchDir("hostile_same_file");
    copyTree({"sky_sun_latlong.exr", "ground_box_sun.gltf", "ground_box.bin"}, dir);
    const std::string env = dir + "/sky_sun_latlong.exr", before = slurp(env);
    fs::create_hard_link(env, dir + "/hard.exr");
    fs::create_symlink("sky_sun_latlong.exr", dir + "/soft.exr");
    for (const std::string& out : {env, dir + "/hard.exr", dir + "/soft.exr"}) {
        auto r = run(tool("shproject") + " " + q(env) + " -o " + q(out));
        EXPECT_EQ(r.exit_code, 1) << out << ": " << r.err;
        EXPECT_NE(r.err.find("same file as the input"), std::string::npos) << r.err;
        auto i = run(tool("irradiance") + " " + q(env) + " -o " + q(out));
        EXPECT_EQ(i.exit_code, 1) << out << ": " << i.err;
    }
    EXPECT_EQ(slurp(env), before);
    const std::string gltf = dir + "/ground_box_sun.gltf", gltf_before = slurp(gltf);
    const std::string bin_before = slurp(dir + "/ground_box.bin");
    for (const std::string& dep : {gltf, dir + "/ground_box.bin"}) {
        auto r = run(tool("shadowbake") + " " + q(gltf) + " --size 8 -o " + q(dir + "/o") + " --depfile " + q(dep));
        EXPECT_EQ(r.exit_code, 1) << r.err;
    }
    EXPECT_EQ(slurp(gltf), gltf_before);
    EXPECT_EQ(slurp(dir + "/ground_box.bin"), bin_before);
    EXPECT_FALSE(fs::exists(dir + "/o.json"));
    EXPECT_TRUE(temporaries(dir).empty());
}

TEST(HostileOutputs, OutputSetIsAllOrNothing) {
    const std::string dir = scratchDir("hostile_all_or_nothing");
    auto r = run(tool("irradiance") + " " + q(kData + "/sky_sun_latlong.exr") + " --compare --prefilter 4 -o " +
                 q(dir + "/o.exr") + " --report " + q(dir + "/missing/r.json"));
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/o.exr"));
    EXPECT_EQ(probe::test::countFiles(dir), 0);
}

TEST(HostileOutputs, ErrorsNameTheTargetNotTheTemporary) {
    const std::string dir = scratchDir("hostile_error_target");
    auto r =
        run(tool("shadowbake") + " " + q(kData + "/ground_box_sun.gltf") + " --size 8 -o " + q(dir + "/missing/o"));
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_EQ(r.err.find(".tmp"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(dir + "/missing/o_"), std::string::npos) << r.err;
}

TEST(HostileOutputs, ExtensionTheToolWouldNotHonourIsAUsageError) {
    const std::string dir = scratchDir("hostile_extension");
    auto r = run(tool("irradiance") + " " + q(kData + "/sky_sun_latlong.exr") + " -o " + q(dir + "/o.png"));
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("OpenEXR only"), std::string::npos) << r.err;
    EXPECT_EQ(probe::test::countFiles(dir), 0);
}

// Starts `argv` as a child with stderr to `log`; returns its pid.
pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = -1;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    // A test run in the background of a shell inherits SIGINT ignored: the child gets the
    // default dispositions, as from a terminal.
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t defaults;
    sigemptyset(&defaults);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&defaults, sig);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
    if (posix_spawn(&pid, argv[0], &fa, &attr, argv.data(), environ) != 0) pid = -1;
    posix_spawnattr_destroy(&attr);
    posix_spawn_file_actions_destroy(&fa);
    return pid;
}

TEST(HostileOutputs, SignalsRemoveTheTemporaries) {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        const std::string dir = scratchDir("hostile_signal_" + std::to_string(sig));
        // A point light: six cube faces, written one after the other; the first face's temporary
        // exists long before the set commits.
        const pid_t pid = spawn({tool("shadowbake"), kData + "/ground_box_point.gltf", "--size", "2048", "--threads",
                                 "1", "-o", dir + "/o"},
                                dir + ".log");
        ASSERT_GT(pid, 0);
        bool seen = false;
        for (int k = 0; k < 60000 && !seen; ++k) {
            seen = !temporaries(dir).empty();
            if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        ASSERT_TRUE(seen) << "no temporary appeared";
        ::kill(pid, sig);
        int status = 0;
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        ASSERT_TRUE(WIFSIGNALED(status)) << "signal " << sig << ": the bake finished first";
        EXPECT_EQ(WTERMSIG(status), sig);
        EXPECT_TRUE(temporaries(dir).empty()) << "signal " << sig;
        EXPECT_EQ(probe::test::countFiles(dir), 0);
    }
}

// ---------------------------------------------------------------------------------------------
// Smaller

TEST(HostileOptions, NegativeThreadsHasAShortMessage) {
    for (const char* t : {"shproject", "shadowbake", "irradiance"}) {
        auto r = run(tool(t) + " --threads -1 x");
        EXPECT_EQ(r.exit_code, 1) << t;
        EXPECT_LT(r.err.size(), 200u) << r.err;
        EXPECT_EQ(r.err.find("7976931348623157"), std::string::npos) << r.err;
    }
}

TEST(HostileOptions, ProbeviewEvMustBeFinite) {
    if (!fs::exists(tool("probeview"))) GTEST_SKIP() << "probeview not built";
    const std::string dir = scratchDir("hostile_ev");
    for (const char* ev : {"nan", "inf", "-inf"}) {
        auto r = run(tool("probeview") + " --sheet " + q(kData + "/sky_sun_latlong.exr") + " --sh x.json --ev " + ev +
                     " -o " + q(dir + "/o.png"));
        EXPECT_EQ(r.exit_code, 1) << ev << ": " << r.err;
    }
    EXPECT_EQ(probe::test::countFiles(dir), 0);
}

}  // namespace
