// MultipartForm against bodies as curl (PrusaSlicer's libcurl form), browsers and hostile
// clients write them: every part's bytes exactly, and every malformed body refused by position.
#include "daemon/multipart_form.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.hpp"

namespace zipfab::daemon {
namespace {

using ::testing::HasSubstr;

std::string content(std::string_view body, const MultipartPart& part) {
  return std::string(body.substr(part.offset, part.size));
}

TEST(MultipartForm, ReadsCurlsFormAsPrusaSlicerSendsIt) {
  const std::string boundary = "------------------------a1b2c3d4e5f6";
  const std::string gcode = "G28\r\nG1 X1\n\r\n--not-the-boundary\r\n";
  const std::string body =
      "--" + boundary + "\r\nContent-Disposition: form-data; name=\"print\"\r\n\r\ntrue\r\n--" +
      boundary + "\r\nContent-Disposition: form-data; name=\"path\"\r\n\r\n\r\n--" + boundary +
      "\r\nContent-Disposition: form-data; name=\"file\"; "
      "filename=\"box; \\\"a\\\".gcode\"\r\nContent-Type: "
      "application/octet-stream\r\n\r\n" +
      gcode + "\r\n--" + boundary + "--\r\n";
  EXPECT_EQ(MultipartForm::boundary_of("multipart/form-data; boundary=" + boundary), boundary);
  EXPECT_EQ(
      MultipartForm::boundary_of("Multipart/Form-Data; charset=x; boundary=\"" + boundary + "\""),
      boundary);
  const auto form = MultipartForm::parse(body, boundary);
  ASSERT_EQ(form.parts().size(), 3u);
  EXPECT_EQ(content(body, *form.find("print")), "true");
  EXPECT_EQ(content(body, *form.find("path")), "");
  EXPECT_FALSE(form.find("print")->filename);
  const auto* file = form.find("file");
  ASSERT_NE(file, nullptr);
  EXPECT_EQ(file->filename, "box; \"a\".gcode");
  EXPECT_EQ(file->content_type, "application/octet-stream");
  EXPECT_EQ(content(body, *file), gcode);
  EXPECT_EQ(form.find("nope"), nullptr);
}

TEST(MultipartForm, TakesPreamblesBareLineFeedsAndExtendedNames) {
  const std::string body =
      "preamble\n--b\nContent-Disposition: form-data; name=file; "
      "filename*=UTF-8''t%C3%A9%20st.gcode\n\nA\n--b--";
  const auto form = MultipartForm::parse(body, "b");
  ASSERT_EQ(form.parts().size(), 1u);
  EXPECT_EQ(form.parts()[0].filename, "t\xc3\xa9 st.gcode");
  EXPECT_EQ(content(body, form.parts()[0]), "A");
}

TEST(MultipartForm, RefusesMalformedBodiesNamingTheByte) {
  const auto refused = [](const std::string& body) {
    try {
      MultipartForm::parse(body, "b");
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(refused(""), HasSubstr("does not hold the boundary"));
  EXPECT_THAT(refused("--bX"), HasSubstr("byte 3: the boundary is not followed by a line end"));
  EXPECT_THAT(refused("--b\r\nContent-Type: x\r\n\r\nA\r\n--b--"),
              HasSubstr("no Content-Disposition"));
  EXPECT_THAT(refused("--b\r\nContent-Disposition: attachment\r\n\r\nA\r\n--b--"),
              HasSubstr("not form-data"));
  EXPECT_THAT(refused("--b\r\nno colon here\r\n\r\nA\r\n--b--"), HasSubstr("byte 5: 'no colon"));
  EXPECT_THAT(refused("--b\r\nContent-Disposition: form-data; name=\"x\r\n\r\nA\r\n--b--"),
              HasSubstr("not closed"));
  EXPECT_THAT(refused("--b\r\nContent-Disposition: form-data; name=x\r\n\r\nA cut off"),
              HasSubstr("ends inside a part"));
  EXPECT_THAT(refused("--b\r\nContent-Disposition: form-data" + std::string(9000, ' ')),
              HasSubstr("headers do not end"));
  std::string many;
  for (int i = 0; i < 70; ++i) many += "--b\r\nContent-Disposition: form-data; name=x\r\n\r\n\r\n";
  EXPECT_THAT(refused(many + "--b--"), HasSubstr("more than 64 parts"));
  for (const char* type : {"text/plain", "multipart/form-data",
                           "multipart/form-data; boundary=", "multipart/mixed; boundary=b"})
    EXPECT_THROW(MultipartForm::boundary_of(type), InputError) << type;
  EXPECT_THROW(MultipartForm::boundary_of("multipart/form-data; boundary=" + std::string(71, 'x')),
               InputError);
}

}  // namespace
}  // namespace zipfab::daemon
