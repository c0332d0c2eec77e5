// The training settings (vita/train/): the cosine schedule against its formula, and the strict
// `train.*` keys.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <vita/core/error.hpp>
#include <vita/train/cosine_schedule.hpp>
#include <vita/train/options.hpp>

using Catch::Matchers::Contains;

TEST_CASE("cosine schedule: linear warm-up, half a cosine to the final ratio, constant after", "[train]")
{
    const double pi = std::acos(-1.0);
    vita::train::cosine_schedule s{/*total_steps=*/110, /*warmup_steps=*/10, /*final_ratio=*/0.1};
    CHECK(s(0) == Approx(0.1));
    CHECK(s(4) == Approx(0.5));
    CHECK(s(9) == Approx(1.0));
    CHECK(s(10) == Approx(1.0));
    for (int t : {10, 35, 60, 85, 110})
        CHECK(s(t) == Approx(0.1 + 0.9 * 0.5 * (1 + std::cos(pi * (t - 10) / 100.0))));
    CHECK(s(60) == Approx(0.55));
    CHECK(s(110) == Approx(0.1));
    CHECK(s(500) == Approx(0.1));
    vita::train::cosine_schedule plain{4};
    CHECK(plain(0) == 1.0);
    CHECK(plain(2) == Approx(0.5));
    CHECK(plain(4) == Approx(0.0).margin(1e-15));
    CHECK_THROWS_WITH((vita::train::cosine_schedule{10, 10}(0)), Contains("'total_steps'"));
    CHECK_THROWS_WITH((vita::train::cosine_schedule{10, 0, 1.5}(0)), Contains("'final_ratio'"));
    CHECK_THROWS_WITH(plain(-1), Contains("'step'"));
}

TEST_CASE("training options: the paper's defaults, a key/value round trip, strict errors naming the key", "[train]")
{
    const vita::train::train_options d;
    CHECK(d.epochs == 10);
    CHECK(d.lr_encoder == 1e-5);
    CHECK(d.lr_decoder == 5e-6);
    CHECK(d.lr_geometric == 5e-4);

    vita::train::train_options o;
    o.epochs = 3;
    o.batch_size = 8;
    o.accumulate = 2;
    o.lr_geometric = 1.0 / 3.0;
    o.seed = 12345678901234ULL;
    o.arithmetic = vita::train::precision::bfloat16;
    o.amcl_temperature_decay = 0.8;
    o.amcl_temperature_floor = 0.05;
    const auto kv = vita::train::to_key_values(o);
    const auto back = vita::train::train_options_from_key_values(kv, "test");
    CHECK(vita::train::to_key_values(back) == kv);
    CHECK(back.lr_geometric == o.lr_geometric);
    CHECK(back.amcl_temperature_decay == 0.8);
    CHECK(back.amcl_temperature_floor == 0.05);

    using kvs = std::vector<std::pair<std::string, std::string>>;
    const auto read = [](kvs kv) { return vita::train::train_options_from_key_values(kv, "config 'x.yaml'"); };
    CHECK(read({{"encoder", "tiny"}, {"train.epochs", "2"}}).epochs == 2);  // other keys are not its concern
    CHECK_THROWS_WITH(read({{"train.epoch", "2"}}), Contains("config 'x.yaml'") && Contains("'train.epoch'"));
    CHECK_THROWS_WITH(read({{"train.epochs", "two"}}), Contains("'train.epochs'") && Contains("not a non-negative integer"));
    CHECK_THROWS_WITH(read({{"train.epochs", "0"}}), Contains("'train.epochs'"));
    CHECK_THROWS_WITH(read({{"train.batch_size", "6"}, {"train.accumulate", "4"}}), Contains("'train.accumulate'"));
    CHECK_THROWS_WITH(read({{"train.lr.encoder", "-1"}}), Contains("'train.lr.encoder'"));
    CHECK_THROWS_WITH(read({{"train.seed", "-3"}}), Contains("'train.seed'"));
    CHECK_THROWS_WITH(read({{"train.precision", "fp8"}}), Contains("'train.precision'"));
    CHECK(read({{"train.amcl_temperature_decay", "0.7"}}).amcl_temperature_decay == 0.7);
    CHECK_THROWS_WITH(read({{"train.amcl_temperature_decay", "0"}}), Contains("'train.amcl_temperature_decay'"));
    CHECK_THROWS_WITH(read({{"train.amcl_temperature_decay", "1.5"}}), Contains("'train.amcl_temperature_decay'"));
    CHECK_THROWS_WITH(read({{"train.amcl_temperature_floor", "-1"}}), Contains("'train.amcl_temperature_floor'"));
    CHECK_THROWS_WITH(read({{"train.epochs", "2"}, {"train.epochs", "3"}}), Contains("given twice"));
}
