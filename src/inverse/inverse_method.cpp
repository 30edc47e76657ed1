#include "inverse/inverse_method.h"

#include <stdexcept>

namespace skinspace {

namespace {

constexpr const char* kNames[] = {
#define SKINSPACE_METHOD_NAME(name) #name,
    SKINSPACE_INVERSE_METHODS(SKINSPACE_METHOD_NAME)
#undef SKINSPACE_METHOD_NAME
};
constexpr int kCount = int(sizeof(kNames) / sizeof(kNames[0]));

}  // namespace

InverseMethod parse_inverse_method(const std::string& name) {
    for (int i = 0; i < kCount; ++i)
        if (name == kNames[i]) return InverseMethod(i);
    throw std::invalid_argument("inverse method '" + name + "' is not one of: " + inverse_method_names());
}

const char* inverse_method_name(InverseMethod method) {
    const int i = int(method);
    return i >= 0 && i < kCount ? kNames[i] : "unknown";
}

std::string inverse_method_names() {
    std::string s;
    for (int i = 0; i < kCount; ++i) s += (i ? ", " : "") + std::string(kNames[i]);
    return s;
}

}  // namespace skinspace
