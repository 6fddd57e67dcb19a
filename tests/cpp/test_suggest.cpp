// "Did you mean": the core's one nearest-name helper (suggest.hpp).
#include <gtest/gtest.h>

#include "snnctrl/methods.hpp"
#include "snnctrl/suggest.hpp"
#include "snnctrl/types.hpp"

using namespace snnctrl;

TEST(Suggest, NearestNameCaseInsensitive) {
  EXPECT_EQ(edit_distance("LQG", "lqg"), 0u);
  EXPECT_EQ(edit_distance("lamda", "lambda"), 1u);
  EXPECT_EQ(edit_distance("lqr-msfi", "lqr-msif"), 1u);  // a swap of neighbours is one edit
  const std::vector<std::string> keys = {"N", "lambda", "mu", "nu", "D_scale"};
  EXPECT_EQ(suggest("lamda", keys), "lambda");
  EXPECT_EQ(suggest("n", keys), "N");
  EXPECT_EQ(suggest("A", keys), "");  // no single letter for another
  EXPECT_EQ(suggest("zzzzzz", keys), "");
  EXPECT_EQ(did_you_mean("d_scal", keys), "did you mean 'D_scale'? ");
  EXPECT_EQ(short_list({"a", "b", "c"}, 2), "a, b, ... (1 more)");
}

TEST(Suggest, MethodsAreCaseInsensitiveAndSuggested) {
  EXPECT_EQ(method_info("SNN-LQG").name, "snn-lqg");
  try {
    method_info("snn-lqq");
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("method: did you mean 'snn-lqg'? unknown method 'snn-lqq'", 0), 0u);
  }
}
