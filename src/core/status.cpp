// The names of Status's error codes.
#include "tsao/tsao.h"

namespace tsao {

const char* errorCodeName(ErrorCode code) {
  switch (code) {
    case ErrorCode::None:
      return "none";
    case ErrorCode::InvalidSetting:
      return "invalid-setting";
    case ErrorCode::InvalidInput:
      return "invalid-input";
    case ErrorCode::InvalidArgument:
      return "invalid-argument";
    case ErrorCode::Io:
      return "io";
    case ErrorCode::MalformedData:
      return "malformed-data";
    case ErrorCode::Unsupported:
      return "unsupported";
    case ErrorCode::Device:
      return "device";
  }
  return "unknown";
}

}  // namespace tsao
