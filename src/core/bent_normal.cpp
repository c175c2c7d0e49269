// The public face of the bent normal's octahedral encoding (tsao.h): the shared code's.
#include "shared/bent.h"
#include "tsao/tsao.h"

namespace tsao {

glm::vec2 encodeBentNormal(glm::vec3 unit) { return shader::tsao_octahedralEncode(unit); }
glm::vec3 decodeBentNormal(glm::vec2 encoded) { return shader::tsao_octahedralDecode(encoded); }

}  // namespace tsao
