// libFuzzer entry for fuzzImageDecode (fuzz/Harnesses.h).
#include "Harnesses.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    return trompe::fuzz::fuzzImageDecode(data, size);
}
