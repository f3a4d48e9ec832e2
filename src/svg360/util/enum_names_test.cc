#include "svg360/util/enum_names.h"

#include <gtest/gtest.h>

namespace svg360 {
namespace {

enum class Fruit { kApple, kPear, kPlum };
constexpr EnumNames<Fruit, 3> kFruitNames{{{Fruit::kApple, "apple"}, {Fruit::kPear, "pear"}, {Fruit::kPlum, "plum"}}};

TEST(EnumNames, NamesAndValuesRoundTrip) {
  EXPECT_EQ(NameOf(kFruitNames, Fruit::kPear), "pear");
  EXPECT_EQ(ValueNamed(kFruitNames, "plum", "--fruit"), Fruit::kPlum);
  EXPECT_EQ(NamesList(kFruitNames), "apple, pear or plum");
  EXPECT_EQ(NameOf(kFruitNames, static_cast<Fruit>(7)), "?");
}

TEST(EnumNames, AnUnknownNameIsRefusedWithTheChoices) {
  try {
    ValueNamed(kFruitNames, "kiwi", "--fruit");
    FAIL() << "kiwi was accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--fruit: expected apple, pear or plum, got 'kiwi'");
  }
  Fruit f = Fruit::kApple;
  EXPECT_FALSE(FindValueNamed(kFruitNames, "Apple", f));  // names are case-sensitive
  EXPECT_TRUE(FindValueNamed(kFruitNames, "pear", f));
  EXPECT_EQ(f, Fruit::kPear);
}

}  // namespace
}  // namespace svg360
