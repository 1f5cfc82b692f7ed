// The source specs parsed without opening anything (io/source_spec.hpp): bad specs are InputErrors
// naming the key, good ones write back as text that parses to the same spec.
#include <gtest/gtest.h>

#include <string>

#include "memsnav/core/error.hpp"
#include "memsnav/io/source_spec.hpp"

using memsnav::io::format_source_spec;
using memsnav::io::parse_source_spec;

TEST(SourceSpec, GoodSpecsWriteBackToTheSameSpec) {
  for (const std::string spec :
       {"sim:stationary", "sim:walk.yaml,enable=random_walk+temperature,testbed=testbed-2007,preroll_s=2.5,duration_s=0.1,unit=7",
        "iio:ads1015,channels=acc_x:voltage0+acc_y:voltage1,gyro_z:voltage2,rate=100,mode=buffer,buffer=64",
        "iio:mpu6050,root=/sys/bus/iio,rate=1e3", "i2c:1:0x49,chip=ads1015,channels=a,b,rate=250,fsr=2.048,units=counts",
        "i2c:/dev/i2c-1:72", "serial:/dev/ttyACM0,baud=921600,timeout_ms=500,reconnect_s=0.1,profile=p",
        "imu_tk:acc.mat,gyro.mat", "imu_tk:,gyro.mat"}) {
    SCOPED_TRACE(spec);
    const auto parsed = parse_source_spec(spec);
    ASSERT_TRUE(parsed);
    const std::string text = format_source_spec(*parsed);
    const auto again = parse_source_spec(text);
    ASSERT_TRUE(again) << text;
    EXPECT_TRUE(*again == *parsed) << text;
    EXPECT_EQ(format_source_spec(*again), text);
  }
  EXPECT_FALSE(parse_source_spec("csv:file.csv"));
  EXPECT_FALSE(parse_source_spec("/path/without/scheme"));
}

TEST(SourceSpec, BadSpecsAreRefusedNamingTheKey) {
  const struct {
    std::string spec, field;
  } cases[] = {{"sim:stationary,duration_s=-1", "duration_s"}, {"sim:stationary,duration_s=nan", "duration_s"},
               {"sim:stationary,preroll_s=1e300", "preroll_s"},  {"sim:stationary,errors=most", "errors"},
               {"sim:stationary,enable=warp_drive", "enable"},     {"sim:,errors=all", "scenario"},
               {"sim:stationary,colour=red", "colour"},            {"iio:dev,rate=0", "rate"},
               {"iio:dev,buffer=1", "buffer"},                     {"i2c:1:0x50", "address"},
               {"i2c:1:0x48,fsr=3", "fsr"},                        {"serial:/dev/tty,baud=-5", "baud"},
               {"sim:", ""}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.spec);
    try {
      (void)parse_source_spec(c.spec);
      ADD_FAILURE() << "accepted";
    } catch (const memsnav::InputError& e) {
      EXPECT_EQ(e.field(), c.field) << e.what();
      EXPECT_FALSE(e.message().empty());
      EXPECT_EQ(e.file().rfind(c.spec.substr(0, c.spec.find(':') + 1), 0), 0u) << e.what();
    }
  }
}
