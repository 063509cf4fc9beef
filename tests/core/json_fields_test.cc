// The checks of the fields of users' JSON files (core/json_fields): each message names the file
// and the field, says what was expected and what was there, as written out here.
#include "core/json_fields.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "core/error.h"

namespace plavis::core {
namespace {

std::string Message(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(JsonFields, ReadTheirValues) {
  const Json doc = Json::parse(R"({"s": "aba", "n": -2.5, "i": 42, "b": true,
                                   "ss": ["a", ""], "nn": [1, 2.5]})");
  EXPECT_EQ(StringField(doc["s"], "d.json", "s"), "aba");
  EXPECT_EQ(NumberField(doc["n"], "d.json", "n"), -2.5);
  EXPECT_EQ(IntegerField(doc["i"], "d.json", "i", 0, 42), 42);
  EXPECT_TRUE(BooleanField(doc["b"], "d.json", "b"));
  EXPECT_EQ(StringListField(doc["ss"], "d.json", "ss"), (std::vector<std::string>{"a", ""}));
  EXPECT_EQ(NumberListField(doc["nn"], "d.json", "nn"), (std::vector<double>{1, 2.5}));
  EXPECT_EQ(StringField(Json(""), "d.json", "s", /*allow_empty=*/true), "");
}

TEST(JsonFields, NameTheFileTheFieldAndWhatWasThere) {
  EXPECT_EQ(Message([] { StringField(Json(5), "exp.json", "responses[5].text"); }),
            "exp.json: 'responses[5].text': expected a string, got number");
  EXPECT_EQ(Message([] { StringField(Json(""), "exp.json", "name"); }),
            "exp.json: 'name': expected a non-empty string");
  EXPECT_EQ(Message([] { NumberField(Json("x"), "d.json", "noise.level_dbfs"); }),
            "d.json: 'noise.level_dbfs': expected a number, got string");
  EXPECT_EQ(Message([] { IntegerField(Json("7"), "exp.json", "break_every", 0, 100000); }),
            "exp.json: 'break_every': expected an integer, got string");
  EXPECT_EQ(Message([] { IntegerField(Json(2.5), "exp.json", "blocks", 1, 100); }),
            "exp.json: 'blocks': expected an integer, got 2.5");
  EXPECT_EQ(Message([] { IntegerField(Json(-1), "exp.json", "sessions[1].practice", 0, 1000); }),
            "exp.json: 'sessions[1].practice': expected an integer in 0 … 1000, got -1");
  EXPECT_EQ(Message([] { IntegerField(Json(18446744073709551615ULL), "e.json", "k", 0, 9); }),
            "e.json: 'k': expected an integer in 0 … 9");
  EXPECT_EQ(Message([] { StringListField(Json::parse(R"(["a", 3])"), "d.json", "vowels"); }),
            "d.json: 'vowels': expected an array of strings, got 3 in it");
  EXPECT_EQ(Message([] { NumberListField(Json("0"), "d.json", "snr_db"); }),
            "d.json: 'snr_db': expected an array of numbers, got string");
  EXPECT_EQ(Message([] { BooleanField(Json(1), "d.json", "crossfade"); }),
            "d.json: 'crossfade': expected true or false, got 1");
}

TEST(JsonFields, RefuseAnUnknownKeyListingTheKnownOnes) {
  const Json doc = Json::parse(R"({"name": "x", "colour": 1})");
  EXPECT_EQ(Message([&] {
              CheckKnownKeys(doc, {"seed", "name"}, "exp.json", "");
            }),
            "exp.json: 'colour': unknown key (known: name, seed)");
  EXPECT_EQ(Message([&] {
              CheckKnownKeys(doc, {"seed", "name"}, "exp.json", "sessions[0]");
            }),
            "exp.json: 'sessions[0].colour': unknown key (known: name, seed)");
  EXPECT_EQ(Message([&] {
              CheckKnownKeys(doc, {"name", "colour"}, "exp.json", "");
            }),
            "(no error)");
}

TEST(JsonFields, FieldLocationIsTheMessagesPrefix) {
  EXPECT_EQ(FieldLocation("d.json", "noise.kind"), "d.json: 'noise.kind'");
  EXPECT_EQ(Message([] { FieldError("d.json", "noise.kind", "expected white"); }),
            "d.json: 'noise.kind': expected white");
}

}  // namespace
}  // namespace plavis::core
