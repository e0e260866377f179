// The one flag parser of palletdockd, palletctl and the health probe, and
// the help it renders from a flag table.
#include "core/cli/command_line.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/cli/flag.h"

namespace palletdock::cli {
namespace {

const std::vector<Flag> kTable = {
    {"out", "FILE", "where to write"},
    {"step", "M", "sample spacing, m", "0.05"},
    {"json", "", "print JSON"},
};

TEST(CommandLineTest, TakesBothValueFormsSwitchesAndPositionals) {
  const StatusOr<CommandLine> cl =
      CommandLine::Parse({"a.json", "--out", "x", "--step=0.1", "--json", "--", "--b"}, kTable);
  ASSERT_TRUE(cl.ok()) << cl.status().message();
  EXPECT_EQ(*cl->Value("out"), "x");
  EXPECT_DOUBLE_EQ(*cl->Double("step", 0.0), 0.1);
  EXPECT_TRUE(cl->Has("json"));
  EXPECT_EQ(cl->positional(), (std::vector<std::string>{"a.json", "--b"}));
}

TEST(CommandLineTest, TheLastValueWinsAndAllAreKept) {
  const StatusOr<CommandLine> cl = CommandLine::Parse({"--out", "a", "--out=b"}, kTable);
  ASSERT_TRUE(cl.ok());
  EXPECT_EQ(*cl->Value("out"), "b");
  EXPECT_EQ(cl->Values("out"), (std::vector<std::string>{"a", "b"}));
}

TEST(CommandLineTest, ErrorsNameTheFlag) {
  EXPECT_EQ(CommandLine::Parse({"--oot", "a"}, kTable).status().message(),
            "unknown option --oot (see --help)");
  EXPECT_EQ(CommandLine::Parse({"--out"}, kTable).status().message(), "--out needs a value");
  EXPECT_EQ(CommandLine::Parse({"--json=1"}, kTable).status().message(), "--json takes no value");
  const StatusOr<CommandLine> cl = CommandLine::Parse({"--step", "1cm"}, kTable);
  ASSERT_TRUE(cl.ok());
  EXPECT_EQ(cl->Double("step", 0.0).status().message(), "--step: '1cm' is not a finite number");
}

TEST(CommandLineTest, DoublesTakeDegreesForAngles) {
  const std::vector<Flag> table = {{"pose", "x,y,theta", "m, m, rad"}};
  const StatusOr<CommandLine> cl = CommandLine::Parse({"--pose", "1,2,90deg"}, table);
  ASSERT_TRUE(cl.ok());
  const StatusOr<std::vector<double>> pose = cl->Doubles("pose", 3, {2});
  ASSERT_TRUE(pose.ok());
  EXPECT_DOUBLE_EQ((*pose)[2], M_PI / 2);
  EXPECT_FALSE(cl->Doubles("pose", 2, {2}).ok());
}

TEST(CommandLineTest, StopAtHelpIgnoresWhatFollows) {
  EXPECT_FALSE(CommandLine::Parse({"--help", "--bogus"}, {{"help", "", "this text"}}).ok());
  EXPECT_TRUE(CommandLine::Parse({"--help", "--bogus"}, {{"help", "", "this text"}}, true).ok());
}

TEST(CommandLineDeathTest, ReadingAnUndeclaredFlagAborts) {
  const StatusOr<CommandLine> cl = CommandLine::Parse({}, kTable);
  ASSERT_TRUE(cl.ok());
  EXPECT_DEATH(cl->Has("ouput"), "--ouput is read but not in the command's flag table");
}

TEST(FlagHelpTest, AlignsWrapsAndShowsDefaults) {
  EXPECT_EQ(FlagHelp(kTable),
            "  --out FILE  where to write\n"
            "  --step M    sample spacing, m (default 0.05)\n"
            "  --json      print JSON\n");
  const std::string wrapped =
      FlagHelp({{"x", "", "one two three four five six seven eight nine ten"}}, 31);
  EXPECT_EQ(wrapped,
            "  --x  one two three four five\n"
            "       six seven eight nine ten\n");
  // A default is never cut from its "(default".
  EXPECT_EQ(FlagHelp({{"x", "N", "one two three four", "12345"}}, 30),
            "  --x N  one two three four\n"
            "         (default 12345)\n");
}

TEST(FlagHelpTest, FormatsNumbersShortestFirst) {
  EXPECT_EQ(FormatNumber(10.0), "10");
  EXPECT_EQ(FormatNumber(0.3), "0.3");
  EXPECT_EQ(FormatNumber(16777216.0), "16777216");
  EXPECT_EQ(FormatNumber(0.01), "0.01");
  EXPECT_EQ(FormatNumber(1e-6), "1e-06");
  EXPECT_EQ(DefaultNote("0.3"), " (default 0.3)");
  EXPECT_EQ(DefaultNote("the shipped model"), " (default: the shipped model)");
}

}  // namespace
}  // namespace palletdock::cli
