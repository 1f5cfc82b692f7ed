// The IIO source against a directory tree laid out like sysfs/IIO (scan_elements, buffer/, attributes,
// a data file standing for /dev/iio:deviceN), libiio's local context failing cleanly on a machine
// without IIO devices, and libiio's XML context: its description of a device and iio_channel_convert
// held against the sysfs reader and the core decoder.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "expect_error.hpp"
#include "memsnav/core/iio_scan.hpp"
#include "memsnav/io/iio_source.hpp"
#include "memsnav/io/sources.hpp"
#include "iio_tree.hpp"

namespace memsnav::io {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::FakeIioTree;
using test::get;
using test::put;

constexpr std::int64_t kT0 = 5'000'000'000;
constexpr std::int64_t kP = 10'000'000;  // 100 Hz

TEST(IioSource, ReadsScansFromTheSysfsTreeWithTimestampsAndScale) {
  FakeIioTree t;
  t.append({0, 1, 2}, {{{100, -200, 2047}, kT0}, {{101, -201, 0}, kT0 + kP}, {{-2048, 5, 7}, kT0 + 2 * kP}});
  {
    auto src = open_source("iio:ads1015,channels=acc_x:voltage0,acc_y:in_voltage1,gyro_z:voltage2,rate=100,root=" +
                           t.root());
    ASSERT_EQ(src->layout().size(), 3U);
    EXPECT_EQ(src->layout().channels[0].name, "acc_x_mV");
    EXPECT_EQ(src->layout().channels[2].unit, Unit::mV);
    EXPECT_EQ(get(t.dev / "scan_elements/in_voltage1_en"), "1");
    EXPECT_EQ(get(t.dev / "scan_elements/in_timestamp_en"), "1");
    EXPECT_EQ(get(t.dev / "buffer/enable"), "1");
    EXPECT_EQ(get(t.dev / "sampling_frequency"), "100");
    EXPECT_EQ(get(t.dev / "current_timestamp_clock"), "monotonic");
    EXPECT_EQ(get(t.dev / "buffer/length"), "64");
    EXPECT_DOUBLE_EQ(src->info().rate_hz, 100.0);
    Frame f;
    ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
    EXPECT_EQ(f.t_ns, kT0);
    EXPECT_DOUBLE_EQ(f.value[0], 200.0);
    EXPECT_DOUBLE_EQ(f.value[1], -400.0);
    EXPECT_DOUBLE_EQ(f.value[2], 4094.0);
    EXPECT_EQ(f.saturated, 1U << 2);  // 2047 is full scale
    ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
    EXPECT_EQ(f.t_ns, kT0 + kP);
    EXPECT_EQ(f.seq, 1U);
    ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
    EXPECT_DOUBLE_EQ(f.value[0], -4096.0);
    EXPECT_EQ(f.saturated, 1U);
    EXPECT_EQ(src->poll(f, 30ms), PollStatus::timeout);
    // More data arrives later: the same open source delivers it.
    t.append({0, 1, 2}, {{{1, 2, 3}, kT0 + 3 * kP}});
    ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
    EXPECT_DOUBLE_EQ(f.value[2], 6.0);
    const auto s = src->stats();
    EXPECT_EQ(s.frames, 4U);
    EXPECT_EQ(s.timeouts, 1U);
    EXPECT_EQ(s.dropped_frames, 0U);
  }
  EXPECT_EQ(get(t.dev / "buffer/enable"), "0");  // stopped when the source goes
}

TEST(IioSource, ChannelSubsetChangesTheScanLayoutAndDefaultsToAll) {
  FakeIioTree t;
  t.append({1}, {{{-7}, kT0}, {{9}, kT0 + kP}});
  auto src = open_source("iio:iio:device0,channels=voltage1,trigger=memsnav-hrt,root=" + t.root());
  EXPECT_EQ(get(t.dev / "trigger/current_trigger"), "memsnav-hrt");
  EXPECT_EQ(get(t.dev / "scan_elements/in_voltage0_en"), "0");
  EXPECT_EQ(get(t.dev / "scan_elements/in_voltage1_en"), "1");
  EXPECT_EQ(get(t.dev / "sampling_frequency"), "1600");  // no rate=: left alone
  ASSERT_EQ(src->layout().size(), 1U);
  EXPECT_EQ(src->layout().channels[0].name, "voltage1_mV");
  Frame f;
  ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
  EXPECT_DOUBLE_EQ(f.value[0], -14.0);
  ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
  EXPECT_DOUBLE_EQ(f.value[0], 18.0);
  FakeIioTree all;
  auto a = open_source("iio:0,root=" + all.root());
  EXPECT_EQ(a->layout().size(), 3U);
}

TEST(IioSource, CountsWithoutScaleAndGapsAndDuplicateTimesInStats) {
  FakeIioTree t;
  fs::remove(t.dev / "in_voltage_scale");
  t.append({0}, {{{1}, kT0}, {{2}, kT0 + kP}, {{3}, kT0 + 4 * kP}, {{4}, kT0 + 4 * kP}});
  auto src = open_source("iio:ads1015,channels=voltage0,rate=100,root=" + t.root());
  EXPECT_EQ(src->layout().channels[0].name, "voltage0_counts");
  Frame f;
  std::vector<std::int64_t> times;
  for (int i = 0; i < 4; ++i) {
    ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
    EXPECT_DOUBLE_EQ(f.value[0], i + 1.0);
    times.push_back(f.t_ns);
  }
  EXPECT_EQ(times[3], times[2] + 1);  // nudged: times strictly increase
  const auto s = src->stats();
  EXPECT_EQ(s.time_gaps, 1U);
  EXPECT_EQ(s.dropped_frames, 2U);  // 3 periods between the 2nd and 3rd scan: 2 lost
  EXPECT_EQ(s.duplicate_times, 1U);
}

TEST(IioSource, DeviceVanishingIsAnInputError) {
  FakeIioTree t;
  t.append({0, 1, 2}, {{{1, 2, 3}, kT0}});
  auto src = open_source("iio:ads1015,root=" + t.root());
  Frame f;
  ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
  fs::remove_all(t.dev);
  const auto e = test::catch_input([&] { src->poll(f, 50ms); });
  EXPECT_EQ(e.file(), "iio:ads1015");
  EXPECT_NE(std::string(e.what()).find("iio:device0 vanished"), std::string::npos);
}

TEST(IioSource, BadTreesAndSpecsNameWhatIsWrong) {
  FakeIioTree t;
  const auto none = test::catch_input([&] { open_source("iio:mpu6050,root=" + t.root()); });
  EXPECT_EQ(none.field(), "device");
  EXPECT_NE(std::string(none.what()).find("devices: iio:device0 (ads1015)"), std::string::npos);
  const auto empty = test::catch_input([&] { open_source("iio:ads1015,root=" + t.root() + "/nothing"); });
  EXPECT_NE(std::string(empty.what()).find("no IIO devices"), std::string::npos);
  const auto chan = test::catch_input([&] { open_source("iio:ads1015,channels=voltage7,root=" + t.root()); });
  EXPECT_EQ(chan.field(), "channels");
  EXPECT_NE(std::string(chan.what()).find("it has: voltage0, voltage1, voltage2, timestamp"), std::string::npos);
  EXPECT_EQ(test::catch_input([&] { open_source("iio:ads1015,gain=2,root=" + t.root()); }).field(), "gain");
  EXPECT_EQ(test::catch_input([&] { open_source("iio:ads1015,channels=a:voltage0,a:voltage1,root=" + t.root()); }).field(),
            "channels");
  EXPECT_EQ(test::catch_input([&] { open_source("iio:ads1015,rate=0,root=" + t.root()); }).field(), "rate");
  EXPECT_EQ(test::catch_input([&] { open_source("iio:ads1015,channels=timestamp,root=" + t.root()); }).field(),
            "channels");
  put(t.dev / "scan_elements/in_voltage2_type", "le:s12/16>>9");
  const auto type = test::catch_input([&] { open_source("iio:ads1015,root=" + t.root()); });
  EXPECT_NE(type.file().find("in_voltage2_type"), std::string::npos);
  EXPECT_NE(std::string(type.what()).find("exceed the storage"), std::string::npos);
  fs::remove_all(t.dev / "trigger");
  put(t.dev / "scan_elements/in_voltage2_type", "le:s12/16>>4");
  EXPECT_EQ(test::catch_input([&] { open_source("iio:ads1015,trigger=x,root=" + t.root()); }).field(), "trigger");
  FakeIioTree nofreq;
  fs::remove(nofreq.dev / "sampling_frequency");
  EXPECT_EQ(test::catch_input([&] { open_source("iio:ads1015,rate=50,root=" + nofreq.root()); }).field(), "rate");
  FakeIioTree nodata;
  fs::remove(nodata.data);
  const auto chardev = test::catch_input([&] { open_source("iio:ads1015,root=" + nodata.root()); });
  EXPECT_NE(std::string(chardev.what()).find("no such character device"), std::string::npos);
}

// An MCP3008 behind the mcp320x driver: in_voltageN_raw and a shared scale, no buffer.
struct FakeRawTree {
  test::ScratchDir dir{"iio-raw"};
  fs::path dev = dir.path() / "sys/bus/iio/devices/iio:device1";
  FakeRawTree() {
    put(dev / "name", "mcp3008");
    put(dev / "in_voltage_scale", "3.222656250");  // 3.3 V / 1024 counts, mV
    for (int i = 0; i < 8; ++i) put(dev / ("in_voltage" + std::to_string(i) + "_raw"), std::to_string(100 * i));
  }
  std::string root() const { return dir.path().string(); }
};

TEST(IioSource, RawModeReadsDevicesWithoutABufferPacedAtTheRate) {
  FakeRawTree t;
  auto src = open_source("iio:mcp3008,channels=acc_x:voltage1,gyro_z:voltage7,rate=200,root=" + t.root());
  ASSERT_EQ(src->layout().size(), 2U);
  EXPECT_EQ(src->layout().channels[0].name, "acc_x_mV");
  Frame f;
  ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
  EXPECT_DOUBLE_EQ(f.value[0], 100 * 3.22265625);
  EXPECT_DOUBLE_EQ(f.value[1], 700 * 3.22265625);
  EXPECT_EQ(f.seq, 0U);
  const std::int64_t t0 = f.t_ns;
  put(t.dev / "in_voltage1_raw", "1023");
  ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
  EXPECT_DOUBLE_EQ(f.value[0], 1023 * 3.22265625);
  // 200 Hz: never before its 5 ms slot. How late it may be depends on the machine's load (a test
  // descheduled for a whole period loses that slot), so the upper checks hold only when on time.
  const std::int64_t dt = f.t_ns - t0;
  EXPECT_GE(dt, 4'000'000);
  if (dt < 9'000'000) {
    EXPECT_EQ(f.seq, 1U);
  }
  {
    // Slot k is due 5k ms after the first: a poll that returns before then has nothing. (Not 5 ms
    // after the previous frame: a frame sampled late in its slot, as on a loaded machine or under an
    // emulator, is followed by the next slot's sooner.)
    const auto st = src->poll(f, 0ns);
    if (st == PollStatus::frame)
      EXPECT_GE(f.t_ns - t0, static_cast<std::int64_t>(f.seq) * 5'000'000 - 1'000'000) << "a frame before its slot";
    else
      EXPECT_EQ(st, PollStatus::timeout);
  }
  auto all = open_source("iio:1,rate=10,root=" + t.root());
  EXPECT_EQ(all->layout().size(), 8U);  // every raw channel
  put(t.dev / "in_voltage7_raw", "12x");
  const auto bad = test::catch_input([&] { src->poll(f, 1s); });
  EXPECT_NE(bad.file().find("in_voltage7_raw"), std::string::npos);
  fs::remove_all(t.dev);
  const auto gone = test::catch_input([&] { all->poll(f, 1s); });
  EXPECT_NE(std::string(gone.what()).find("iio:device1 vanished"), std::string::npos);
}

TEST(IioSource, RawModeNeedsARateAndBufferModeNeedsScanElements) {
  FakeRawTree t;
  EXPECT_EQ(test::catch_input([&] { open_source("iio:mcp3008,root=" + t.root()); }).field(), "rate");
  EXPECT_EQ(test::catch_input([&] { open_source("iio:mcp3008,mode=buffer,root=" + t.root()); }).field(), "mode");
  EXPECT_EQ(test::catch_input([&] { open_source("iio:mcp3008,mode=fast,root=" + t.root()); }).field(), "mode");
  FakeIioTree b;  // a buffered device can be read by raw values too
  put(b.dev / "in_voltage2_raw", "-3");
  auto src = open_source("iio:ads1015,mode=raw,channels=voltage2,rate=100,root=" + b.root());
  Frame f;
  ASSERT_EQ(src->poll(f, 1s), PollStatus::frame);
  EXPECT_DOUBLE_EQ(f.value[0], -6.0);
  EXPECT_EQ(get(b.dev / "buffer/enable"), "0");  // no buffer started
}

TEST(IioLibiio, LocalContextFailsCleanlyNamingTheDevice) {
  // This machine has no /sys/bus/iio (a container): libiio's local context cannot be made. On a
  // machine with IIO devices the same spec names the missing device instead; both are InputErrors.
  const auto e = test::catch_input([] { open_source("iio:memsnav-no-such-device"); });
  EXPECT_EQ(e.file(), "iio:memsnav-no-such-device");
  EXPECT_EQ(e.field(), "device");
  const std::string w = e.what();
  EXPECT_TRUE(w.find("no IIO devices") != std::string::npos || w.find("no IIO device 'memsnav-no-such-device'") != std::string::npos) << w;
}

// The same device as libiio's XML (what `iio_info -x` or iiod serves).
std::string ads1015_xml() {
  // libiio validates the document against its DOCTYPE: a minimal one for the elements used here.
  std::string x =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>"
      "<!DOCTYPE context [<!ELEMENT context (device)*><!ELEMENT device (channel | attribute)*>"
      "<!ELEMENT channel (scan-element?, attribute*)><!ELEMENT scan-element EMPTY><!ELEMENT attribute EMPTY>"
      "<!ATTLIST context name CDATA #REQUIRED version-major CDATA #REQUIRED version-minor CDATA #REQUIRED "
      "version-git CDATA #REQUIRED><!ATTLIST device id CDATA #REQUIRED name CDATA #IMPLIED>"
      "<!ATTLIST channel id CDATA #REQUIRED type (input|output) #REQUIRED>"
      "<!ATTLIST scan-element index CDATA #REQUIRED format CDATA #REQUIRED scale CDATA #IMPLIED>"
      "<!ATTLIST attribute name CDATA #REQUIRED>]>"
      "<context name=\"xml\" version-major=\"0\" version-minor=\"24\" version-git=\"test\">"
      "<device id=\"iio:device0\" name=\"ads1015\">";
  for (int i = 0; i < 3; ++i)
    x += "<channel id=\"voltage" + std::to_string(i) + "\" type=\"input\"><scan-element index=\"" + std::to_string(i) +
         "\" format=\"le:s12/16&gt;&gt;4\" scale=\"2.000000\" /></channel>";
  x += "<channel id=\"voltage3\" type=\"input\"><scan-element index=\"4\" format=\"be:u10/16&gt;&gt;2\" /></channel>";
  x += "<channel id=\"temp0\" type=\"input\"><scan-element index=\"5\" format=\"le:s24/32&gt;&gt;0\" /></channel>";
  x += "<channel id=\"timestamp\" type=\"input\"><scan-element index=\"3\" format=\"le:s64/64&gt;&gt;0\" /></channel>";
  x += "<attribute name=\"sampling_frequency\" /></device></context>";
  return x;
}

TEST(IioLibiio, XmlContextDescribesTheDeviceLikeTheSysfsReader) {
  FakeIioTree t;
  const fs::path xml = t.dir.path() / "ads1015.xml";
  std::ofstream(xml) << ads1015_xml();
  const std::string uri = "xml:" + xml.string();
  const IioDeviceDesc lib = describe_iio_libiio(uri, "ads1015");
  const IioDeviceDesc sys = describe_iio_sysfs(t.root(), "ads1015");
  EXPECT_EQ(lib.id, "iio:device0");
  EXPECT_EQ(lib.name, "ads1015");
  ASSERT_EQ(lib.channels.size(), 6U);
  ASSERT_EQ(sys.channels.size(), 4U);
  for (std::size_t i = 0; i < sys.channels.size(); ++i) {  // both sorted by scan index
    EXPECT_EQ(lib.channels[i].id, sys.channels[i].id);
    EXPECT_EQ(lib.channels[i].index, sys.channels[i].index);
    EXPECT_EQ(lib.channels[i].type, sys.channels[i].type) << iio_scan_type_text(lib.channels[i].type);
    EXPECT_EQ(lib.channels[i].scale.has_value(), sys.channels[i].scale.has_value()) << lib.channels[i].id;
    if (lib.channels[i].scale && sys.channels[i].scale) {
      EXPECT_DOUBLE_EQ(*lib.channels[i].scale, *sys.channels[i].scale);
    }
  }
}

TEST(IioLibiio, IioChannelConvertAgreesWithTheCoreDecoder) {
  FakeIioTree t;
  const fs::path xml = t.dir.path() / "ads1015.xml";
  std::ofstream(xml) << ads1015_xml();
  const std::string uri = "xml:" + xml.string();
  const IioDeviceDesc lib = describe_iio_libiio(uri, "ads1015");
  const std::vector<std::vector<std::uint8_t>> samples{
      {0x00, 0x00, 0, 0, 0, 0, 0, 0}, {0xf7, 0x7f, 0, 0, 0, 0, 0, 0}, {0x0f, 0x80, 0, 0, 0, 0, 0, 0},
      {0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff}, {0x12, 0x34, 0x56, 0x78, 0x9a, 0xbc, 0xde, 0xf0},
      {0x00, 0x00, 0x80, 0x00, 0x00, 0x00, 0x00, 0x80}};
  int checked = 0;
  for (const auto& c : lib.channels) {
    for (const auto& s : samples) {
      EXPECT_EQ(libiio_convert(uri, "ads1015", c.id, s), iio_scan_decode(c.type, s.data()))
          << c.id << " " << iio_scan_type_text(c.type) << " bytes " << int(s[0]) << "," << int(s[1]);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 36);
}

TEST(IioLibiio, StreamingFromAnXmlContextIsAClearError) {
  FakeIioTree t;
  const fs::path xml = t.dir.path() / "ads1015.xml";
  std::ofstream(xml) << ads1015_xml();
  const auto e = test::catch_input([&] { open_source("iio:ads1015,channels=voltage0,uri=xml:" + xml.string()); });
  EXPECT_EQ(e.file(), "iio:ads1015");
  EXPECT_NE(std::string(e.what()).find("cannot start the buffer of iio:device0"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace memsnav::io
