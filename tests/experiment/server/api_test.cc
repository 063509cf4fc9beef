// The experiment's API called directly, without HTTP or a socket (experiment/server/api.h), on
// the small experiment (tests/experiment/small_experiment.h). The expected values are read off
// that folder by hand: experiment I's ten buttons b d g v z Z R l m n, a plan of 2 practice + 3
// nil trials then 3 natural ones, 1000-byte stimuli whose byte k is 'A' + k mod 26.
#include "experiment/server/api.h"

#include <gtest/gtest.h>

#include <set>
#include <string>

#include "core/error.h"
#include "tests/experiment/small_experiment.h"
#include "tests/test_util.h"

namespace plavis::experiment {
namespace {

using core::Json;
using testing::TempDir;

constexpr const char* kAdmin = "00112233445566778899aabbccddeeff";

/// The API over a fresh small experiment and its store.
class ExperimentApiTest : public ::testing::Test {
 protected:
  ExperimentApiTest()
      : store_(Written(dir_) / "store.sqlite"),
        api_(ReadExperimentDesign(dir_ / "experiment.json"),
             ReadStimulusSet(dir_ / "stimuli", "mp4"), store_, ApiOptions{kAdmin, 3}) {}

  static std::filesystem::path Written(const TempDir& dir) {
    testing::WriteSmallExperiment(dir.path());
    return dir.path();
  }
  /// A new participant's Authorization header.
  std::string NewParticipant() {
    return "Bearer " + api_.CreateParticipant({}).json["token"].get<std::string>();
  }
  static ApiRequest Authorized(const std::string& authorization, const Json& body = nullptr) {
    ApiRequest r;
    r.authorization = authorization;
    if (!body.is_null()) r.body = body.dump();
    return r;
  }
  static Json Answer(const std::string& session, int trial, const std::string& response) {
    return {{"session", session}, {"trial", trial}, {"response", response}, {"rt_ms", 640}};
  }

  TempDir dir_;
  Store store_;
  ExperimentApi api_;
};

/// The status of the ApiError that `call` throws (0 when it throws none), and its message.
template <typename Call>
std::pair<int, std::string> ErrorOf(Call call) {
  try {
    call();
  } catch (const ApiError& e) {
    return {e.status, e.message};
  }
  return {0, ""};
}

TEST_F(ExperimentApiTest, DesignIsWhatThePageNeeds) {
  const ApiAnswer a = api_.Design();
  EXPECT_EQ(a.status, 200);
  EXPECT_EQ(a.json["name"], "experiment-I");
  EXPECT_EQ(a.json["language"], "fr");
  // The shipped en.json and fr.json, and the design's French overrides.
  EXPECT_EQ(a.json["languages"], Json::array({"en", "fr"}));
  EXPECT_EQ(a.json["break_every"], 4);
  EXPECT_EQ(a.json["sessions"], Json::array({"nil", "natural"}));
  ASSERT_EQ(a.json["responses"].size(), 10u);
  EXPECT_EQ(a.json["responses"][6], (Json{{"label", "R"}, {"key", "r"}, {"text", "r"}}));
}

TEST_F(ExperimentApiTest, CreatingParticipantsChecksTheBodyAndHonoursTheKey) {
  const ApiAnswer first = api_.CreateParticipant({});
  EXPECT_EQ(first.status, 201);
  EXPECT_EQ(first.json["participant"], "p0001");
  EXPECT_EQ(first.json["language"], "fr");  // the design's
  EXPECT_EQ(first.json["token"].get<std::string>().size(), 32u);
  EXPECT_FALSE(first.json.contains("simulated"));

  ApiRequest bad;
  bad.body = R"({"simulated": 1})";
  EXPECT_EQ(ErrorOf([&] { api_.CreateParticipant(bad); }),
            std::make_pair(400, std::string("'simulated': expected true or false")));
  bad.body = R"({"language": "de"})";
  try {
    api_.CreateParticipant(bad);
    ADD_FAILURE() << "an unknown language was accepted";
  } catch (const core::InputError& e) {
    EXPECT_STREQ(e.what(), "unknown language 'de' (languages: en, fr)");
  }
  bad.body = R"({"idempotency_key": "short"})";
  EXPECT_EQ(ErrorOf([&] { api_.CreateParticipant(bad); }).first, 400);

  ApiRequest keyed;
  keyed.body = R"({"language": "en", "idempotency_key": "abcdefghijklmnop"})";
  const ApiAnswer second = api_.CreateParticipant(keyed);
  EXPECT_EQ(second.status, 201);
  EXPECT_EQ(second.json["participant"], "p0002");
  const ApiAnswer retried = api_.CreateParticipant(keyed);
  EXPECT_EQ(retried.status, 200);
  EXPECT_EQ(retried.json, second.json);
  keyed.body = R"({"language": "fr", "idempotency_key": "abcdefghijklmnop"})";
  EXPECT_EQ(ErrorOf([&] { api_.CreateParticipant(keyed); }),
            std::make_pair(409, std::string("'idempotency_key': already used to create p0002 "
                                            "with language 'en'")));
  EXPECT_EQ(store_.Participants().size(), 2u);
}

TEST_F(ExperimentApiTest, NextStartsTheFirstSessionWithItsTexts) {
  EXPECT_EQ(ErrorOf([&] { api_.Next({}); }).first, 401);
  EXPECT_EQ(ErrorOf([&] { api_.Next(Authorized("Bearer " + std::string(32, 'a'))); }).first, 401);
  const ApiAnswer a = api_.Next(Authorized(NewParticipant()));
  EXPECT_EQ(a.status, 200);
  EXPECT_EQ(a.json["done"], false);
  EXPECT_EQ(a.json["session"], "nil");
  EXPECT_EQ(a.json["session_index"], 0);
  EXPECT_EQ(a.json["sessions"], 2);
  EXPECT_EQ(a.json["trial"], 0);
  EXPECT_EQ(a.json["practice"], true);
  const std::set<std::string> nil = {"nil/nil_aba.mp4", "nil/nil_ada.mp4", "nil/nil_aga.mp4"};
  const std::string stimulus = a.json["stimulus"];
  EXPECT_EQ(nil.count(stimulus), 1u) << stimulus;
  EXPECT_EQ(a.json["stimulus_url"], "/stimuli/" + stimulus);
  EXPECT_EQ(a.json["preload"].size(), 3u);
  EXPECT_EQ(a.json["session_start"],
            (Json{{"instructions", "Écoutez"}, {"pre_video", nullptr}, {"warning", nullptr}}));
  EXPECT_EQ(a.json["break"], false);
  EXPECT_EQ(a.json["progress"], (Json{{"done", 0}, {"total", 8}}));
}

TEST_F(ExperimentApiTest, SubmittingChecksTheAnswerThenStoresItOnce) {
  const std::string p = NewParticipant();
  EXPECT_EQ(ErrorOf([&] { api_.SubmitResponse(Authorized(p, Answer("nil", 0, "j"))); }),
            std::make_pair(400, std::string("'response': 'j' is not a button label (labels: b d "
                                            "g v z Z R l m n)")));
  EXPECT_EQ(ErrorOf([&] { api_.SubmitResponse(Authorized(p, Answer("plf", 0, "b"))); }),
            std::make_pair(400, std::string("'session': unknown session 'plf'")));
  EXPECT_EQ(ErrorOf([&] { api_.SubmitResponse(Authorized(p, Answer("nil", 3, "b"))); }),
            std::make_pair(400, std::string("trial nil/3 is not the current trial (GET "
                                            "/api/next)")));
  EXPECT_EQ(ErrorOf([&] { api_.SubmitResponse(Authorized(p, Answer("nil", 5, "b"))); }),
            std::make_pair(400, std::string("no trial 5 in session 'nil' of this participant")));
  Json late = Answer("nil", 0, "b");
  late["answered_at"] = "2026-02-29T10:00:00Z";  // 2026 is not a leap year
  EXPECT_EQ(ErrorOf([&] { api_.SubmitResponse(Authorized(p, late)); }).first, 400);
  EXPECT_EQ(store_.ResponseCount(), 0);

  const ApiAnswer stored = api_.SubmitResponse(Authorized(p, Answer("nil", 0, "b")));
  EXPECT_EQ(stored.status, 200);
  EXPECT_EQ(stored.json, (Json{{"stored", true}, {"duplicate", false}}));
  EXPECT_EQ(api_.SubmitResponse(Authorized(p, Answer("nil", 0, "b"))).json,
            (Json{{"stored", true}, {"duplicate", true}}));
  EXPECT_EQ(ErrorOf([&] { api_.SubmitResponse(Authorized(p, Answer("nil", 0, "d"))); }),
            std::make_pair(409, std::string("trial nil/0 was already answered with another "
                                            "response")));
  EXPECT_EQ(store_.ResponseCount(), 1);
  EXPECT_EQ(api_.Progress(Authorized(p)).json,
            (Json{{"done", 1}, {"total", 8}, {"session", "nil"}}));
}

TEST_F(ExperimentApiTest, EventsAreStoredWithoutABody) {
  const std::string p = NewParticipant();
  const ApiAnswer a = api_.AddEvent(Authorized(p, {{"kind", "stall"}, {"detail", {{"ms", 40}}}}));
  EXPECT_EQ(a.status, 204);
  EXPECT_TRUE(a.json.is_null());
  EXPECT_EQ(ErrorOf([&] {
              api_.AddEvent(Authorized(p, {{"kind", "Stall!"}}));
            }),
            std::make_pair(400, std::string("'kind': expected 1 to 32 letters a-z or '_'")));
  EXPECT_EQ(store_.EventCount(), 1);
}

TEST_F(ExperimentApiTest, StringsAreTheShippedOnesWithTheDesignsOverrides) {
  ApiRequest r;
  const Json fr = api_.Strings(r).json;  // the design's language
  EXPECT_EQ(fr["instructions_nil"], "Écoutez");
  EXPECT_EQ(fr["warning_plf"], "Attention");
  r.language = "en";
  const std::string en = api_.Strings(r).json["instructions_nil"];
  EXPECT_EQ(en.rfind("You will hear syllables such as", 0), 0u) << en;
}

TEST_F(ExperimentApiTest, AdminRoutesNeedTheAdminToken) {
  const std::string p = NewParticipant();
  EXPECT_EQ(ErrorOf([&] { api_.AdminStatus(Authorized(p)); }).first, 401);
  EXPECT_EQ(ErrorOf([&] { api_.AdminExport(Authorized("Bearer ")); }).first, 401);
  const Json status = api_.AdminStatus(Authorized(std::string("Bearer ") + kAdmin)).json;
  EXPECT_EQ(status["participants"], 1);
  EXPECT_EQ(status["responses"], 0);
  EXPECT_EQ(status["per_participant"][0]["total"], 8);
  const ContentAnswer log = api_.AdminExport(Authorized(std::string("Bearer ") + kAdmin));
  EXPECT_EQ(log.content_type, "text/tab-separated-values; charset=utf-8");
  // The header of docs/FORMATS.md "Response log", and no row.
  EXPECT_EQ(log.body.rfind("participant\tsession\tblock\ttrial\tcondition\tstimulus\t", 0), 0u);
  EXPECT_EQ(std::count(log.body.begin(), log.body.end(), '\n'), 1);
}

TEST_F(ExperimentApiTest, StimulusRangesAreClampedToTheFile) {
  const auto ranges = [&](std::vector<ByteRange> requested) {
    return api_.Stimulus({"nil/nil_aba.mp4", std::move(requested)}).ranges;
  };
  const StimulusAnswer whole = api_.Stimulus({"nil/nil_aba.mp4", {}});
  EXPECT_EQ(whole.size, 1000u);
  EXPECT_EQ(whole.content_type, "video/mp4");
  EXPECT_TRUE(whole.ranges.empty());
  char bytes[4];
  ASSERT_EQ(whole.file->ReadAt(28, bytes, 4), 4);
  EXPECT_EQ(std::string(bytes, 4), "CDEF");  // bytes 28-31: 'A' + 2 … 'A' + 5
  // bytes=990-2000 is bytes 990-999; bytes=-500 (the last 500) stays a suffix; bytes=1000- of
  // a 1000-byte file is dropped beside a satisfiable range.
  EXPECT_EQ(ranges({{990, 2000}}), (std::vector<ByteRange>{{990, 999}}));
  EXPECT_EQ(ranges({{-1, 500}}), (std::vector<ByteRange>{{-1, 500}}));
  EXPECT_EQ(ranges({{1000, -1}, {0, 9}}), (std::vector<ByteRange>{{0, 9}}));
  try {
    ranges({{1000, -1}, {-1, 0}});
    ADD_FAILURE() << "no 416";
  } catch (const ApiError& e) {
    EXPECT_EQ(e.status, 416);
    EXPECT_EQ(e.message, "range not satisfiable: nil/nil_aba.mp4 has 1000 bytes");
    EXPECT_EQ(
        e.headers,
        (std::vector<std::pair<std::string, std::string>>{{"Content-Range", "bytes */1000"}}));
  }
  EXPECT_EQ(ErrorOf([&] {
              api_.Stimulus({"nil/link.mp4", {}});
            }),
            std::make_pair(404, std::string("no such file in the stimulus set: nil/link.mp4")));
  EXPECT_EQ(ErrorOf([&] { api_.Stimulus({"../experiment.json", {}}); }).first, 404);
  EXPECT_EQ(ErrorOf([] { ExperimentApi::PageFile("strings/../../x"); }).first, 404);
}

}  // namespace
}  // namespace plavis::experiment
