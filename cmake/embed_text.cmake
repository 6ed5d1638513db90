# Writes a C++ file defining `const std::string& FUNCTION()` that returns the text of INPUT,
# so that a page is compiled into its binary (no file to install, nothing fetched).
# Usage: cmake -DINPUT=file -DOUTPUT=file.cpp -DNAMESPACE=ns -DFUNCTION=Name -P embed_text.cmake
file(READ "${INPUT}" text HEX)
string(LENGTH "${text}" hex_length)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${text}")
file(WRITE "${OUTPUT}"
     "// Generated from ${INPUT} by cmake/embed_text.cmake: do not edit.\n"
     "#include <string>\n"
     "namespace ${NAMESPACE} {\n"
     "namespace {\nconst char kText[] = {${bytes}};\n}  // namespace\n"
     "const std::string& ${FUNCTION}() {\n"
     "  static const std::string text(kText, sizeof kText);\n"
     "  return text;\n}\n"
     "}  // namespace ${NAMESPACE}\n")
