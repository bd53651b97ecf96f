# Writes OUT, a C++ source whose function taskseq::client::viewer::FUNCTION() returns the
# bytes of IN: the viewer's scripts ship inside the binary, so a page needs no file at run time.
#   cmake -DIN=file -DOUT=file.cc -DFUNCTION=Name -P embed_asset.cmake
file(READ "${IN}" content)
set(delimiter "tsq_asset")
string(FIND "${content}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} holds the raw-string delimiter )${delimiter}\"")
endif()
file(WRITE "${OUT}.tmp"
  "// Generated from ${IN} by client/viewer/embed_asset.cmake. Do not edit.\n"
  "#include \"client/viewer/viewer_assets.h\"\n\n"
  "namespace taskseq::client::viewer {\n\n"
  "std::string_view ${FUNCTION}() {\n"
  "  static constexpr char kText[] = R\"${delimiter}(" "${content}" ")${delimiter}\";\n"
  "  return {kText, sizeof(kText) - 1};\n"
  "}\n\n"
  "}  // namespace taskseq::client::viewer\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
