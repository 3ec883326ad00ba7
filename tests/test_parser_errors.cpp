// SPDX-License-Identifier: MIT
// Every error path of the .npz / .npy and BVH readers, each reached by a small input made here and
// checked by its message (the fuzzers only check that bad input is rejected without a crash; these
// check that it is rejected for the right reason, named the way a user reads it).
#include <gtest/gtest.h>

#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "engine/error.h"
#include "tests/kernel_check.h"
#include "vmp/io/asf_amc.h"
#include "vmp/io/bvh.h"
#include "vmp/io/npz.h"

namespace {

using Bytes = std::vector<uint8_t>;
using vmp_test::error_of;

void put16(Bytes& b, uint32_t x) { b.push_back(uint8_t(x)), b.push_back(uint8_t(x >> 8)); }
void put32(Bytes& b, uint32_t x) { put16(b, x & 0xffff), put16(b, x >> 16); }

// A .npy image: magic, version, header length, the header dict as given, then `body`.
Bytes npy(const std::string& header, const Bytes& body = {}, uint8_t major = 1) {
  Bytes b = {0x93, 'N', 'U', 'M', 'P', 'Y', major, 0};
  if (major == 1) put16(b, uint32_t(header.size()));
  else put32(b, uint32_t(header.size()));
  b.insert(b.end(), header.begin(), header.end());
  b.insert(b.end(), body.begin(), body.end());
  return b;
}

Bytes doubles(size_t n) { return Bytes(n * 8, 0); }

std::string npy_error(const Bytes& b) {
  return error_of([&] { vmp::parse_npy(b.data(), b.size(), "x.npy"); });
}

// One zip local-file entry as np.savez writes it; the fields a test breaks are parameters.
struct ZipEntry {
  std::string name = "a.npy";
  Bytes data;
  uint16_t flags = 0, method = 0;
  uint32_t csize = ~0u, usize = ~0u;  // ~0u: the data's size
  Bytes extra;
  uint16_t name_len = 0xffff, extra_len = 0xffff;  // 0xffff: the real lengths
};

Bytes zip(const ZipEntry& e) {
  Bytes b;
  put32(b, 0x04034b50), put16(b, 20), put16(b, e.flags), put16(b, e.method), put32(b, 0), put32(b, 0);
  put32(b, e.csize == ~0u ? uint32_t(e.data.size()) : e.csize);
  put32(b, e.usize == ~0u ? uint32_t(e.data.size()) : e.usize);
  put16(b, e.name_len == 0xffff ? uint32_t(e.name.size()) : e.name_len);
  put16(b, e.extra_len == 0xffff ? uint32_t(e.extra.size()) : e.extra_len);
  b.insert(b.end(), e.name.begin(), e.name.end());
  b.insert(b.end(), e.extra.begin(), e.extra.end());
  b.insert(b.end(), e.data.begin(), e.data.end());
  return b;
}

std::string npz_error(const Bytes& b) {
  return error_of([&] { vmp::NpzFile::from_bytes(b, "x.npz"); });
}

const std::string kGoodHeader = "{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }";

#define EXPECT_ERROR(got, want) EXPECT_NE((got).find(want), std::string::npos) << "wanted '" << (want) << "', got '" << (got) << "'"

TEST(NpyErrors, EachIsNamed) {
  EXPECT_EQ(npy_error(npy(kGoodHeader, doubles(2))), "");  // the baseline the cases below break
  EXPECT_ERROR(npy_error(Bytes{'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'}), "x.npy: not a .npy array");
  EXPECT_ERROR(npy_error(Bytes{0x93, 'N', 'U'}), "x.npy: not a .npy array");
  EXPECT_ERROR(npy_error(Bytes{0x93, 'N', 'U', 'M', 'P', 'Y', 2, 0, 1, 0}), "x.npy: truncated .npy header");
  Bytes past = npy(kGoodHeader);
  past[8] = 0xff;  // a header length beyond the image
  EXPECT_ERROR(npy_error(past), "x.npy: .npy header runs past the end");
  EXPECT_ERROR(npy_error(npy("{'fortran_order': False, 'shape': (2,), }", doubles(2))), ".npy header has no descr");
  EXPECT_ERROR(npy_error(npy("{'descr': '<f8', 'shape': (2,), }", doubles(2))), ".npy header has no fortran_order");
  EXPECT_ERROR(npy_error(npy("{'descr': '<f8', 'fortran_order': False, }", doubles(2))), ".npy header has no shape");
  EXPECT_ERROR(npy_error(npy("{'descr': '<f8', 'fortran_order': True, 'shape': (2,), }", doubles(2))),
               "Fortran-ordered arrays are not supported");
  EXPECT_ERROR(npy_error(npy("{'descr': '<f8', 'fortran_order': False, 'shape': (two,), }", doubles(2))),
               "bad shape in .npy header");
  EXPECT_ERROR(npy_error(npy("{'descr': '<f8', 'fortran_order': False, 'shape': (1234567890123,), }", doubles(2))),
               "a shape entry is too large");
  EXPECT_ERROR(npy_error(npy("{'descr': '>f8', 'fortran_order': False, 'shape': (2,), }", doubles(2))),
               "dtype >f8 is not little-endian");
  EXPECT_ERROR(npy_error(npy("{'descr': '<fx', 'fortran_order': False, 'shape': (2,), }", doubles(2))),
               "unsupported dtype <fx");
  EXPECT_ERROR(npy_error(npy("{'descr': '<f12345', 'fortran_order': False, 'shape': (2,), }", doubles(2))),
               "unsupported dtype <f12345");
  EXPECT_ERROR(npy_error(npy("{'descr': '<f0', 'fortran_order': False, 'shape': (2,), }", doubles(2))),
               "unsupported dtype <f0");
  EXPECT_ERROR(npy_error(npy("{'descr': '<c8', 'fortran_order': False, 'shape': (2,), }", doubles(2))),
               "unsupported dtype <c8");
  EXPECT_ERROR(npy_error(npy("{'descr': '<f2', 'fortran_order': False, 'shape': (2,), }", doubles(2))),
               "unsupported dtype <f2");
  EXPECT_ERROR(npy_error(npy(kGoodHeader, doubles(1))), "the shape needs more bytes than the file holds");
  // Huge dimensions must not overflow into a small element count.
  EXPECT_ERROR(npy_error(npy("{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296, 16), }", doubles(2))),
               "the shape needs more bytes than the file holds");
  // A 0-d '<U4' string needs 4 UTF-32 units (16 bytes); 8 are there.
  EXPECT_ERROR(npy_error(npy("{'descr': '<U4', 'fortran_order': False, 'shape': (), }", Bytes(8, 'a'))),
               "shape needs 16 bytes, the file holds fewer");
}

TEST(NpzErrors, EachIsNamed) {
  ZipEntry good;
  good.data = npy(kGoodHeader, doubles(2));
  EXPECT_EQ(npz_error(zip(good)), "");  // the baseline the cases below break
  EXPECT_EQ(vmp::NpzFile::from_bytes(zip(good), "x.npz").get("a").shape, (std::vector<uint64_t>{2}));

  EXPECT_ERROR(error_of([] { vmp::NpzFile("/nonexistent/vmp/x.npz"); }), "/nonexistent/vmp/x.npz: cannot open");
  EXPECT_ERROR(npz_error(Bytes{'P', 'K', 1, 2}), "x.npz: not an .npz archive (no arrays found)");
  EXPECT_ERROR(npz_error({}), "x.npz: not an .npz archive (no arrays found)");

  ZipEntry e = good;
  e.name_len = 4000;
  EXPECT_ERROR(npz_error(zip(e)), "x.npz: truncated zip header");

  e = good;
  e.extra = {0x01, 0x00, 0x20, 0x00};  // a zip64 field announcing 32 bytes, none there
  EXPECT_ERROR(npz_error(zip(e)), "x.npz: a.npy: corrupt zip extra field");

  e = good;
  e.flags = 0x08;
  EXPECT_ERROR(npz_error(zip(e)), "x.npz: a.npy: streamed zip entries are not supported");

  e = good;
  e.flags = 0x08;
  e.name = std::string("a\0b\n.npy", 8);  // shown escaped: a NUL would end the message
  EXPECT_ERROR(npz_error(zip(e)), "x.npz: a\\x00b\\x0a.npy: streamed zip entries are not supported");

  e = good;
  e.csize = uint32_t(good.data.size() + 100);
  EXPECT_ERROR(npz_error(zip(e)), "x.npz: a.npy: truncated");

  e = good;
  e.method = 12;  // bzip2
  EXPECT_ERROR(npz_error(zip(e)), "x.npz: array 'a': unsupported zip compression method 12");

  e = good;
  e.method = 8;
  e.usize = 0xfffffff0u;  // far more than deflate can make of the bytes there
  EXPECT_ERROR(npz_error(zip(e)), "x.npz: array 'a': corrupt zip entry (claims 4294967280 bytes from");

  e = good;
  e.method = 8;
  e.data = Bytes(40, 0xff);  // not a deflate stream
  e.usize = 100;
  EXPECT_ERROR(npz_error(zip(e)), "x.npz: array 'a': corrupt compressed data");

  e = good;
  e.data = Bytes{'n', 'o', 't', ' ', 'n', 'p', 'y', '!', '!', '!'};
  EXPECT_ERROR(npz_error(zip(e)), "x.npz: array 'a': not a .npy array");

  EXPECT_ERROR(error_of([&] { vmp::NpzFile::from_bytes(zip(good), "x.npz").get("poses"); }),
               "x.npz: array 'poses' is missing");
}

TEST(NpzErrors, WriterRefusesArraysThatDoNotFillTheirShape) {
  const std::string path = testing::TempDir() + "/vmp_parser_errors.npz";
  vmp::NpzArray values{{2, 3}, std::vector<double>(5, 0.0)};
  EXPECT_ERROR(error_of([&] { vmp::write_npz(path, {{"poses", values}}); }),
               "write_npz: array 'poses' has 5 values for a shape of 6");
  EXPECT_ERROR(error_of([&] { vmp::write_npz(path, {{"image", vmp::NpzArray::uint8({4, 4}, Bytes(15))}}); }),
               "write_npz: array 'image' has 15 bytes for a shape of 16");
}

std::string bvh_error(const std::string& text) {
  return error_of([&] {
    std::istringstream in(text);
    vmp::parse_bvh(in, "x.bvh");
  });
}

const std::string kHierarchy =
    "HIERARCHY\n"
    "ROOT hips\n"
    "{\n"
    "  OFFSET 0 0 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT knee\n"
    "  {\n"
    "    OFFSET 0 -1 0\n"
    "    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 -1 0\n"
    "    }\n"
    "  }\n"
    "}\n";
const std::string kMotion = "MOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 0 0 0 0 0 0\n";

TEST(BvhErrors, EachNamesTheLine) {
  EXPECT_EQ(bvh_error(kHierarchy + kMotion), "");  // the baseline the cases below break
  EXPECT_ERROR(error_of([] { vmp::load_bvh("/nonexistent/vmp/x.bvh"); }), "/nonexistent/vmp/x.bvh: cannot open");
  EXPECT_ERROR(bvh_error("HIERARCHY\n{\n"), "x.bvh:2: '{' without a joint");
  EXPECT_ERROR(bvh_error("HIERARCHY\nJOINT a\n"), "x.bvh:2: JOINT outside a joint");
  EXPECT_ERROR(bvh_error("HIERARCHY\nEnd Site\n"), "x.bvh:2: End outside a joint");
  EXPECT_ERROR(bvh_error("HIERARCHY\nOFFSET 0 0 0\n"), "x.bvh:2: OFFSET outside a joint");
  EXPECT_ERROR(bvh_error("HIERARCHY\nROOT a\n{\nOFFSET 0 zero 0\n"), "x.bvh:4: OFFSET needs three numbers");
  EXPECT_ERROR(bvh_error("HIERARCHY\nCHANNELS 3 Xrotation Yrotation Zrotation\n"), "x.bvh:2: CHANNELS outside a joint");
  EXPECT_ERROR(bvh_error("HIERARCHY\nROOT a\n{\nCHANNELS 7\n"), "x.bvh:4: CHANNELS needs a count from 0 to 6");
  EXPECT_ERROR(bvh_error("HIERARCHY\nROOT a\n{\nCHANNELS -1\n"), "x.bvh:4: CHANNELS needs a count from 0 to 6");
  EXPECT_ERROR(bvh_error("HIERARCHY\nROOT a\n{\nCHANNELS three\n"), "x.bvh:4: CHANNELS needs a count from 0 to 6");
  EXPECT_ERROR(bvh_error("HIERARCHY\nROOT a\n{\nEnd Site\n{\nCHANNELS 1 Xrotation\n"), "x.bvh:6: an End Site has no channels");
  EXPECT_ERROR(bvh_error("HIERARCHY\nROOT a\n{\nCHANNELS 1 Xrotation\nCHANNELS 1 Yrotation\n"),
               "x.bvh:5: a second CHANNELS line for joint a");
  EXPECT_ERROR(bvh_error("HIERARCHY\nROOT a\n{\nCHANNELS 3 Xrotation Yrotation\n"), "x.bvh:4: fewer channel names than announced");
  EXPECT_ERROR(bvh_error("HIERARCHY\nROOT a\n{\nCHANNELS 1 Wrotation\n"), "x.bvh:4: unknown channel Wrotation");
  EXPECT_ERROR(bvh_error("HIERARCHY\nROOT a\n{\nCHANNELS 1 Xscale\n"), "x.bvh:4: unknown channel Xscale");
  EXPECT_ERROR(bvh_error("HIERARCHY\n}\n"), "x.bvh:2: unbalanced '}'");
  EXPECT_ERROR(bvh_error("HIERARCHY\nROOT a\n{\nMOTION\n"), "x.bvh:4: MOTION inside the hierarchy");
  EXPECT_ERROR(bvh_error("HIERARCHY\nROOT a\n{\nSCALE 2\n"), "x.bvh:4: unexpected 'SCALE'");
  EXPECT_ERROR(bvh_error(kHierarchy + "MOTION\nFrames: 1\nFrame Time: 0.04\nzero 0 0 0 0 0 0 0 0\n"),
               "x.bvh:19: expected a number, found 'zero'");
  EXPECT_ERROR(bvh_error(kHierarchy + "MOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 0 x 0 0 0 0\n"),
               "x.bvh:19: a frame value is not a number");
  EXPECT_ERROR(bvh_error(kHierarchy + "MOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 0 0 0 0 0\n"),
               "x.bvh:19: frame has 8 values, the hierarchy has 9 channels");
  EXPECT_ERROR(bvh_error(kHierarchy + "MOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 0 0 0 0 0 0 0\n"),
               "x.bvh:19: frame has 10 values, the hierarchy has 9 channels");
  EXPECT_ERROR(bvh_error("HIERARCHY\nMOTION\nFrames: 0\n"), "x.bvh: no joints");
  EXPECT_ERROR(bvh_error(kHierarchy + "MOTION\nFrames: 0\nFrame Time: 0.04\n"), "x.bvh: no frames");
}

}  // namespace

// ASF skeletons and AMC motions (vmp/io/asf_amc.h): every rejection names the line.
namespace {

const std::string kAsf = ":units\n  length 0.45\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n"
                         ":bonedata\n  begin\n    name a\n    direction 0 1 0\n    length 2\n    axis 0 0 0 XYZ\n"
                         "    dof rx rz\n  end\n:hierarchy\n  begin\n    root a\n  end\n";

std::string asf_error(const std::string& text) {
  return error_of([&] {
    std::istringstream in(text);
    vmp::parse_asf(in, "x.asf");
  });
}

std::string amc_error(const std::string& text) {
  std::istringstream a(kAsf);
  const vmp::AsfSkeleton sk = vmp::parse_asf(a, "x.asf");
  return error_of([&] {
    std::istringstream in(text);
    vmp::parse_amc(in, sk, "x.amc");
  });
}

std::string with(const std::string& from, const std::string& to) {
  std::string s = kAsf;
  s.replace(s.find(from), from.size(), to);
  return s;
}

}  // namespace

TEST(AsfErrors, EachNamesTheLine) {
  EXPECT_EQ(asf_error(kAsf), "");  // the baseline the cases below break
  EXPECT_ERROR(error_of([] { vmp::load_asf("/nonexistent/vmp/x.asf"); }), "cannot open the ASF skeleton '/nonexistent/vmp/x.asf'");
  EXPECT_ERROR(asf_error(with("length 0.45", "length 0")), "x.asf:2: the length unit must be positive");
  EXPECT_ERROR(asf_error(with("length 0.45", "length half")), "x.asf:2: expected the length unit, found 'half'");
  EXPECT_ERROR(asf_error(with("angle deg", "angle grad")), "x.asf:3: angle is deg or rad, not 'grad'");
  EXPECT_ERROR(asf_error(with("order TX", "order QX")), "x.asf:5: the root's order takes TX TY TZ RX RY RZ, not 'QX'");
  EXPECT_ERROR(asf_error(with("order TX TY", "order TX TX")), "x.asf:5: the root's order names TX twice");
  EXPECT_ERROR(asf_error(with("  axis XYZ\n:bonedata", "  axis XQZ\n:bonedata")), "x.asf:6: the root's axis is an order like XYZ");
  EXPECT_ERROR(asf_error(with("  axis XYZ\n:bonedata", "  axis XYX\n:bonedata")), "x.asf:6: the root's axis is an order like XYZ");
  EXPECT_ERROR(asf_error(with("axis 0 0 0 XYZ", "axis 0 0 0 XXZ")), "x.asf:12: an axis order is three different letters");
  EXPECT_ERROR(asf_error(with("axis 0 0 0 XYZ", "axis 0 zero 0 XYZ")), "x.asf:12: expected an axis angle, found 'zero'");
  EXPECT_ERROR(asf_error(with("dof rx rz", "dof rx tx")), "x.asf:13: dof 'tx' is not supported");
  EXPECT_ERROR(asf_error(with("dof rx rz", "dof rx rx")), "x.asf:13: dof rx twice");
  EXPECT_ERROR(asf_error(with("direction 0 1 0", "direction 0 0 0")), "x.asf:14: bone a has no direction");
  EXPECT_ERROR(asf_error(with("length 2", "length -2")), "x.asf:11: a negative bone length");
  EXPECT_ERROR(asf_error(with("name a", "id 1")), "x.asf:14: a bone without a name");
  EXPECT_ERROR(asf_error(with("name a", "name root")), "x.asf:14: a bone may not be called root");
  EXPECT_ERROR(asf_error(with("  end\n:hierarchy", "  end\n  begin\n    name a\n    direction 1 0 0\n  end\n:hierarchy")),
               "x.asf:18: a second bone called a");
  EXPECT_ERROR(asf_error(with("  begin\n    name a", "  begin\n  begin\n    name a")), "x.asf:9: begin inside a bone");
  EXPECT_ERROR(asf_error(with("    name a\n", "    name a\n:hierarchy\n")), "x.asf:10: a section starts inside a bone");
  EXPECT_ERROR(asf_error(with(":bonedata\n  begin", ":bonedata\n  id 1\n  begin")), "x.asf:8: 'id' outside a bone's begin ... end");
  EXPECT_ERROR(asf_error(with(":bonedata\n  begin", ":bonedata\n  end\n  begin")), "x.asf:8: end outside a bone");
  EXPECT_ERROR(asf_error(kAsf.substr(0, kAsf.find("  end\n:hierarchy"))), "x.asf:13: the file ends inside a bone");
  EXPECT_ERROR(asf_error(with("root a", "root b")), "x.asf: the hierarchy names b, which is no bone");
  EXPECT_ERROR(asf_error(with("root a", "root a\n    root a")), "x.asf: the hierarchy places a twice");
  EXPECT_ERROR(asf_error(with("root a", "")), "x.asf: bone a is not in the hierarchy under root");
  EXPECT_ERROR(asf_error(with(":hierarchy", ":other")), "x.asf: an ASF skeleton needs :root, :bonedata and :hierarchy");
  EXPECT_ERROR(asf_error(with("  order TX TY TZ RX RY RZ\n", "")), "x.asf: the root has no order");
}

TEST(AmcErrors, EachNamesTheLine) {
  const std::string frame = "1\nroot 0 1 2 3 4 5\na 10 20\n";
  EXPECT_EQ(amc_error(":FULLY-SPECIFIED\n:DEGREES\n" + frame), "");
  EXPECT_ERROR(amc_error(""), "x.amc: the motion has no frames");
  EXPECT_ERROR(amc_error("root 0 1 2 3 4 5\n"), "x.amc:1: 'root' before the first frame number");
  EXPECT_ERROR(amc_error("2\nroot 0 1 2 3 4 5\na 1 2\n"), "x.amc:1: frame 2 where frame 1 was due");
  EXPECT_ERROR(amc_error(frame + "3\n"), "x.amc:4: frame 3 where frame 2 was due");
  EXPECT_ERROR(amc_error("1\na 1 2\n"), "x.amc:2: frame 1 gives no root");
  EXPECT_ERROR(amc_error("1\nroot 0 1 2 3 4 5\n2\n"), "x.amc:3: frame 1 gives no values for bone a");
  EXPECT_ERROR(amc_error("1\nroot 0 1 2 3 4 5\nroot 0 1 2 3 4 5\n"), "x.amc:3: the root twice in one frame");
  EXPECT_ERROR(amc_error(frame + "a 1 2\n"), "x.amc:4: bone a twice in one frame");
  EXPECT_ERROR(amc_error("1\nroot 0 1 2 3 4 5\nb 1 2\n"), "x.amc:3: 'b' is no bone of the skeleton");
  EXPECT_ERROR(amc_error("1\nroot 0 1 2 3 4 5\na 1\n"), "x.amc:3: expected a value for a");
  EXPECT_ERROR(amc_error("1\nroot 0 1 2 3 4 5\na 1 inf\n"), "x.amc:3: expected a value for a, found 'inf'");
  EXPECT_ERROR(amc_error("1\nroot 0 1 2 3 4 5\na 1 2 3\n"), "x.amc:3: a has more values than its 2 degrees of freedom");
  std::istringstream a(kAsf);
  const vmp::AsfSkeleton sk = vmp::parse_asf(a, "x.asf");
  EXPECT_ERROR(error_of([&] { vmp::load_amc("/nonexistent/vmp/x.amc", sk); }), "cannot open the AMC motion '/nonexistent/vmp/x.amc'");
}
