# Embeds the files of rtl_templates/ into the binary (sim/rtl/rtl_template.h reads the table), so
# the files stay the source of truth and an installed shiftlaw needs no source tree.
#   cmake -DSOURCE_DIR=<rtl_templates> -DFILES=a,b/c -DOUTPUT=<file.cpp> -P embed.cmake
# Run at build time, whenever one of the files changes (CMakeLists.txt: RTL_TEMPLATES).
string(REPLACE "," ";" FILES "${FILES}")
set(entries "")
set(arrays "")
set(index 0)
foreach(file IN LISTS FILES)
  file(READ "${SOURCE_DIR}/${file}" hex HEX)
  string(LENGTH "${hex}" digits)
  math(EXPR size "${digits} / 2")
  # Bytes, not a raw string: any text embeds, whatever delimiters it holds. The trailing 0 keeps
  # an empty file's array legal.
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  string(APPEND arrays "const unsigned char file${index}[] = {${bytes}0};\n")
  string(APPEND entries "    {\"${file}\", file${index}, ${size}},\n")
  math(EXPR index "${index} + 1")
endforeach()
set(text "// Generated from rtl_templates/ by rtl_templates/embed.cmake. Do not edit.
#include \"sim/rtl/rtl_template.h\"

namespace shiftlaw::sim::detail {
namespace {
${arrays}} // namespace

const EmbeddedTemplate kRtlTemplates[] = {
${entries}};
const size_t kNumRtlTemplates = ${index};
} // namespace shiftlaw::sim::detail
")
file(WRITE "${OUTPUT}" "${text}")
