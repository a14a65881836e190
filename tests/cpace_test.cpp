// CPace over ristretto255 with SHA-512 against the CFRG draft's test vectors
// (draft-irtf-cfrg-cpace, "Test vector for CPace using group ristretto255 and hash
// SHA-512", and its string utilities), and its abort on shares that are not group elements.
#include <catch2/catch.hpp>
#include <string>

#include "net/cpace.h"

using namespace sparring::net;

namespace {

cpace::Bytes hex(std::string s) {
  std::erase_if(s, [](char c) { return c == ' ' || c == '\n'; });
  cpace::Bytes out;
  for (size_t i = 0; i + 1 < s.size(); i += 2) out.push_back(static_cast<uint8_t>(std::stoi(s.substr(i, 2), nullptr, 16)));
  return out;
}

template <size_t N>
std::array<uint8_t, N> fixed(const std::string& s) {
  const cpace::Bytes b = hex(s);
  REQUIRE(b.size() == N);
  std::array<uint8_t, N> a;
  std::copy(b.begin(), b.end(), a.begin());
  return a;
}

cpace::Bytes text(const std::string& s) { return {s.begin(), s.end()}; }

template <class A>
cpace::Bytes bytes(const A& a) { return {a.begin(), a.end()}; }

// The draft's inputs for ristretto255.
const cpace::Bytes kPrs = text("Password");
const cpace::Bytes kCi = hex("0b415f696e69746961746f720b425f726573706f6e646572");
const cpace::Bytes kSid = hex("7e4b4791d6a8ef019b936c79fb7f2c57");
const cpace::Bytes kADa = text("ADa"), kADb = text("ADb");
const std::string kYa = "d6bac480f2c386c394efc7c47adb9925dcd2630b64f240c50f8d0eec482b9157";
const std::string kYb = "3ea7e0b19560d7c0b0f5734f63b955286dfa8232b5ebe63324e2d9e7433f7258";
const std::string kya = "da3d23700a9e5699258aef94dc060dfda5ebb61f02a5ea77fad53f4ff0976d08";
const std::string kyb = "d2316b454718c35362d83d69df6320f38578ed5984651435e2949762d900b80d";

}  // namespace

TEST_CASE("CPace's length-value encoding matches the draft's vectors", "[net][cpace]") {
  CHECK(cpace::prependLen(cpace::Bytes{}) == hex("00"));
  CHECK(cpace::prependLen(text("1234")) == hex("0431323334"));
  cpace::Bytes b127(127), b128(128);
  for (int i = 0; i < 128; ++i) {
    b128[i] = static_cast<uint8_t>(i);
    if (i < 127) b127[i] = static_cast<uint8_t>(i);
  }
  const cpace::Bytes p127 = cpace::prependLen(b127), p128 = cpace::prependLen(b128);
  CHECK(p127.size() == 128);
  CHECK(p127[0] == 0x7f);
  CHECK(p128.size() == 130);
  CHECK((p128[0] == 0x80 && p128[1] == 0x01 && p128[2] == 0x00 && p128[129] == 0x7f));
  CHECK(cpace::lvCat({text("1234"), text("5"), cpace::Bytes{}, text("678")}) == hex("043132333401350003363738"));
}

TEST_CASE("CPace's generator for ristretto255 and SHA-512 matches the draft's vectors", "[net][cpace]") {
  const cpace::Bytes dsi = text(cpace::kDsi);
  CHECK(cpace::generatorString(dsi, kPrs, kCi, kSid) ==
        hex("11435061636552697374726574746f3235350850617373776f726464"
            "00000000000000000000000000000000000000000000000000000000"
            "00000000000000000000000000000000000000000000000000000000"
            "00000000000000000000000000000000000000000000000000000000"
            "00000000000000000000000000000000180b415f696e69746961746f"
            "720b425f726573706f6e646572107e4b4791d6a8ef019b936c79fb7f"
            "2c57"));
  CHECK(cpace::calculateGenerator(kPrs, kCi, kSid) ==
        fixed<32>("222b6b195fe84b1652badb6f6a3ae3d24341e7306967f0b8115b40d5698c7e56"));
  // Another password, channel or session gives another generator.
  CHECK(cpace::calculateGenerator(text("Passwore"), kCi, kSid) != cpace::calculateGenerator(kPrs, kCi, kSid));
  CHECK(cpace::calculateGenerator(kPrs, kCi, text("sid")) != cpace::calculateGenerator(kPrs, kCi, kSid));
}

TEST_CASE("CPace's shares, secret point and session key match the draft's vectors", "[net][cpace]") {
  const cpace::Point g = cpace::calculateGenerator(kPrs, kCi, kSid);
  const auto ya = fixed<32>(kya), yb = fixed<32>(kyb);
  const auto Ya = cpace::scalarMult(ya, g), Yb = cpace::scalarMult(yb, g);
  REQUIRE(Ya);
  REQUIRE(Yb);
  CHECK(*Ya == fixed<32>(kYa));
  CHECK(*Yb == fixed<32>(kYb));
  const auto Ka = cpace::scalarMultVfy(ya, *Yb), Kb = cpace::scalarMultVfy(yb, *Ya);
  REQUIRE(Ka);
  REQUIRE(Kb);
  const auto K = fixed<32>("80b69a8a76457ab6a4d7f887a4bf6b55a2f80ac19c333f917a05fc9887c8b40f");
  CHECK(*Ka == K);
  CHECK(*Kb == K);
  CHECK(bytes(cpace::intermediateKey(kSid, K, *Ya, kADa, *Yb, kADb)) ==
        hex("b69effbf61b51d56401c0f65601abe428de8206feaaf0e32198896dcae7b35cd"
            "2b38950a39dfd5d4a79164614c2984f7daa460b588c1e80c3fa2068af7900447"));
  // The associated data and the transcript's order count.
  CHECK(cpace::intermediateKey(kSid, K, *Ya, kADb, *Yb, kADa) != cpace::intermediateKey(kSid, K, *Ya, kADa, *Yb, kADb));
}

TEST_CASE("CPace's scalar_mult_vfy matches the draft on a valid point and refuses its invalid ones", "[net][cpace]") {
  const auto s = fixed<32>("7cd0e075fa7955ba52c02759a6c90dbbfc10e6d40aea8d283e407d88cf538a05");
  const auto X = fixed<32>("2c3c6b8c4f3800e7aef6864025b4ed79bd599117e427c41bd47d93d654b4a51c");
  const auto product = cpace::scalarMultVfy(s, X);
  REQUIRE(product);
  CHECK(*product == fixed<32>("7c13645fe790a468f62c39beb7388e541d8405d1ade69d1778c5fe3e7f6b600e"));
  // Y_i1 does not decode; Y_i2 is the neutral element's encoding: both must abort.
  CHECK_FALSE(cpace::scalarMultVfy(s, fixed<32>("2b3c6b8c4f3800e7aef6864025b4ed79bd599117e427c41bd47d93d654b4a51c")));
  CHECK_FALSE(cpace::scalarMultVfy(s, cpace::Point{}));
}

TEST_CASE("CPace's key confirmation tags agree only on the same session key", "[net][cpace]") {
  const cpace::Point g = cpace::calculateGenerator(kPrs, kCi, kSid);
  const cpace::Scalar ya = cpace::sampleScalar(), yb = cpace::sampleScalar();
  CHECK(ya != yb);
  CHECK(ya[31] <= 0x0f);
  const cpace::Point Ya = *cpace::scalarMult(ya, g), Yb = *cpace::scalarMult(yb, g);
  const cpace::Key iskA = cpace::intermediateKey(kSid, *cpace::scalarMultVfy(ya, Yb), Ya, kADa, Yb, kADb);
  const cpace::Key iskB = cpace::intermediateKey(kSid, *cpace::scalarMultVfy(yb, Ya), Ya, kADa, Yb, kADb);
  REQUIRE(cpace::sameKey(iskA, iskB));
  const cpace::Key macA = cpace::macKey(kSid, iskA), macB = cpace::macKey(kSid, iskB);
  CHECK(cpace::sameKey(cpace::confirmationTag(macA, Yb, kADb), cpace::confirmationTag(macB, Yb, kADb)));
  CHECK_FALSE(cpace::sameKey(cpace::confirmationTag(macA, Ya, kADa), cpace::confirmationTag(macB, Yb, kADb)));
  // B with another password: another generator, another key, a tag A refuses.
  const cpace::Point g2 = cpace::calculateGenerator(text("Passwore"), kCi, kSid);
  const cpace::Point Yb2 = *cpace::scalarMult(yb, g2);
  const cpace::Key iskB2 = cpace::intermediateKey(kSid, *cpace::scalarMultVfy(yb, Ya), Ya, kADa, Yb2, kADb);
  const cpace::Key iskA2 = cpace::intermediateKey(kSid, *cpace::scalarMultVfy(ya, Yb2), Ya, kADa, Yb2, kADb);
  CHECK_FALSE(cpace::sameKey(cpace::confirmationTag(cpace::macKey(kSid, iskA2), Yb2, kADb),
                             cpace::confirmationTag(cpace::macKey(kSid, iskB2), Yb2, kADb)));
}
