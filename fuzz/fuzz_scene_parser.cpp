// libFuzzer entry for fuzzSceneParser (fuzz/Harnesses.h).
#include "Harnesses.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    return trompe::fuzz::fuzzSceneParser(data, size);
}
