// base/json.h: the exact bytes of both styles (they are the bytes of --json and report.json),
// and strings of any byte that nlohmann's parser reads back as they were.
#include "base/json.h"

#include <limits>
#include <string>

#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace mural {
namespace {

TEST(JsonTest, CompactKeepsTheOrderMembersWereAddedIn) {
  Json o = Json::Object();
  o.Add("z", Json::Bool(true)).Add("a", Json::String("x")).Add("m", Json::Array());
  Json list = Json::Array();
  list.Push(Json::Int(-3)).Push(Json::Bool(false)).Push(Json::Object());
  o.Add("list", list);
  EXPECT_EQ(o.Dump(), R"({"z":true,"a":"x","m":[],"list":[-3,false,{}]})");
}

// The examples of base/json.h.
TEST(JsonTest, HeaderExamples) {
  Json o = Json::Object();
  o.Add("ok", Json::Bool(true)).Add("n", Json::Int(3)).Add("x", Json::Number(0.5));
  EXPECT_EQ(o.Dump(), R"({"ok":true,"n":3,"x":0.5})");
  EXPECT_EQ(o.Dump(JsonStyle::Report()), R"({"ok": true, "n": 3, "x": 0.500000})");
  EXPECT_EQ(Json::Object().Add("o", o).Dump(JsonStyle::Report()),
            "{\n  \"o\": {\"ok\": true, \"n\": 3, \"x\": 0.500000}\n}");
}

TEST(JsonTest, CompactDoublesAreTheShortestTextThatReadsBack) {
  Json a = Json::Array();
  for (double v : {0.1, 1.0, 90.0, -0.0, 1e21, 1e-7, 0.17821643608370616, 34.0 / 3}) {
    a.Push(Json::Number(v));
  }
  EXPECT_EQ(a.Dump(), "[0.1,1,90,-0,1e+21,1e-07,0.17821643608370616,11.333333333333334]");
}

TEST(JsonTest, WhatJsonCannotHoldIsNull) {
  Json a = Json::Array();
  a.Push(Json::Number(std::numeric_limits<double>::quiet_NaN()))
      .Push(Json::Number(std::numeric_limits<double>::infinity()))
      .Push(Json::Number(-std::numeric_limits<double>::infinity()));
  EXPECT_EQ(a.Dump(), "[null,null,null]");
  EXPECT_EQ(a.Dump(JsonStyle::Report()), "[null, null, null]");
}

// report.json's layout: the document and its containers of containers on lines, the rest
// on one line; an empty container on lines keeps an empty line (as report.json always had).
TEST(JsonTest, ReportStyleLaysOutTwoLevelsOnLines) {
  Json doc = Json::Object();
  doc.Add("plan", Json::String("P"))
      .Add("trials", Json::Object().Add("rl", Json::Int(10)).Add("train", Json::Int(5)));
  Json rates = Json::Object();
  rates.Add("rl", Json::Object().Add("1", Json::Number(0.5)).Add("2", Json::Number(1.0 / 3)));
  rates.Add("search", Json::Object());
  doc.Add("success_rate", rates).Add("cases", Json::Array());
  Json tests = Json::Array();
  tests.Push(Json::Object().Add("n", Json::Int(5)).Add("t", Json::Number(-2.5)));
  doc.Add("t_tests", tests);
  EXPECT_EQ(doc.Dump(JsonStyle::Report()),
            "{\n"
            "  \"plan\": \"P\",\n"
            "  \"trials\": {\"rl\": 10, \"train\": 5},\n"
            "  \"success_rate\": {\n"
            "    \"rl\": {\"1\": 0.500000, \"2\": 0.333333},\n"
            "    \"search\": {}\n"
            "  },\n"
            "  \"cases\": [\n"
            "\n"
            "  ],\n"
            "  \"t_tests\": [\n"
            "    {\"n\": 5, \"t\": -2.500000}\n"
            "  ]\n"
            "}");
}

TEST(JsonTest, ARepeatedKeyReplacesItsValueInItsFirstPlace) {
  Json o = Json::Object();
  o.Add("a", Json::Int(1)).Add("b", Json::Int(2)).Add("a", Json::Int(3));
  EXPECT_EQ(o.Dump(), R"({"a":3,"b":2})");
}

TEST(JsonTest, CopiesAreDeep) {
  Json a = Json::Object();
  a.Add("x", Json::Int(1));
  Json b = a;
  b.Add("y", Json::Int(2));
  Json c = Json::Array();
  c = b;
  c.Add("z", Json::Int(3));
  EXPECT_EQ(a.Dump(), R"({"x":1})");
  EXPECT_EQ(b.Dump(), R"({"x":1,"y":2})");
  EXPECT_EQ(c.Dump(), R"({"x":1,"y":2,"z":3})");
}

TEST(JsonTest, EscapesQuotesBackslashesAndEveryControlByte) {
  EXPECT_EQ(Json::String("plain").Dump(), "\"plain\"");
  EXPECT_EQ(Json::String("a\"b\\c").Dump(), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(Json::String("x\ny\tz\x1f").Dump(), "\"x\\ny\\u0009z\\u001f\"");
  EXPECT_EQ(Json::String("\xc3\xa9").Dump(), "\"\xc3\xa9\"");  // UTF-8 passes through
}

// Every ASCII byte, in a value and in a key, reads back through a strict parser unchanged.
TEST(JsonTest, AnyAsciiStringReadsBackAsItWas) {
  std::string all;
  for (int c = 0; c < 0x80; ++c) all += static_cast<char>(c);
  all += "\xc3\xa9 \xe2\x82\xac";  // é €
  Json o = Json::Object();
  o.Add(all, Json::String(all));
  for (const JsonStyle& style : {JsonStyle::Compact(), JsonStyle::Report()}) {
    const std::string text = o.Dump(style);
    ASSERT_TRUE(nlohmann::json::accept(text)) << text;
    const nlohmann::json parsed = nlohmann::json::parse(text);
    ASSERT_TRUE(parsed.contains(all)) << text;
    EXPECT_EQ(parsed.at(all).get<std::string>(), all);
  }
}

}  // namespace
}  // namespace mural
