// A real target model for the following fuzzer to identify and follow.
// Model ids are generated UUIDs, which a fuzzer cannot guess and a checked-in
// seed cannot know: seeds carry kSeedModelId, and the fuzzer swaps in the id
// of a model it made at start from a synthetic 360-degree turn of real
// clothing (tests/target_id/synthetic_turn.h).
#pragma once

#include <string>

namespace pmf::fuzz {

// A UUID's length, so swapping it keeps a serialized message valid.
inline constexpr char kSeedModelId[] = "00000000-0000-4000-8000-00000000feed";

// Makes the model on the fuzz server on first use (aborts when it cannot).
const std::string& FuzzTargetModelId();

// Every kSeedModelId in `bytes` becomes `id` (same length).
void SubstituteModelId(const std::string& id, std::string& bytes);

}  // namespace pmf::fuzz
