/*
 * The fixed-point scalar's out-of-line parts: saturation counters, division, square root,
 * sine and cosine (contracts in rtd/q16.h). Compiled in every build; empty unless
 * RTD_SCALAR_Q16.
 */
#include "rtd/real.h"

#if defined(RTD_SCALAR_Q16)

#if RTD_Q_FRAC < 14
#error "rtd_q16_sincos needs RTD_Q_FRAC >= 14 (its 64-bit phase product; its K below 2^32)"
#endif

static rtd_q16_diag_t counts;

static void bump(uint32_t *c)
{
    if (*c != UINT32_MAX) {
        (*c)++;
    }
}

void rtd_q16_saturated(const int kind)
{
    switch (kind) {
    case RTD_Q16_ADD: bump(&counts.add); break;
    case RTD_Q16_MUL: bump(&counts.mul); break;
    case RTD_Q16_DIV: bump(&counts.div); break;
    case RTD_Q16_SQRT: bump(&counts.sqrt); break;
    default: bump(&counts.convert); break;
    }
}

void rtd_q16_diag_get(rtd_q16_diag_t *out) { *out = counts; }

void rtd_q16_diag_reset(void)
{
    counts.add = counts.mul = counts.div = counts.sqrt = counts.convert = 0;
}

uint32_t rtd_q16_diag_total(void)
{
    const uint64_t t = (uint64_t)counts.add + counts.mul + counts.div + counts.sqrt + counts.convert;
    return t > UINT32_MAX ? UINT32_MAX : (uint32_t)t;
}

/* The slow paths of the 32-bit sums (rtd/q16.h): the 64-bit forms themselves. */
rtd_real_t rtd_q16_add_wide(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_add64(a, b); }
rtd_real_t rtd_q16_sub_wide(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_sub64(a, b); }

#if RTD_Q16_HAVE_MUL32
/* The slow paths of the 32-bit products (rtd/q16.h): the 64-bit forms themselves. */
rtd_real_t rtd_q16_mul_wide(const rtd_real_t a, const rtd_real_t b) { return rtd_q16_mul64(a, b); }
rtd_real_t rtd_q16_madd_wide(const rtd_real_t a, const rtd_real_t b, const rtd_real_t c) { return rtd_q16_madd64(a, b, c); }
rtd_real_t rtd_q16_mdiff_wide(const rtd_real_t a, const rtd_real_t b, const rtd_real_t c, const rtd_real_t d)
{
    return rtd_q16_mdiff64(a, b, c, d);
}
rtd_real_t rtd_q16_mdiff_wide2(const rtd_real_t a, const rtd_real_t b, const uint32_t v, const uint32_t f)
{
    const int64_t cd = (int64_t)rtd_q16_s32(v) * 65536 + (int64_t)f; /* exact: |v| < 2^30 */
    return rtd_q16_sat(rtd_q16_round((int64_t)a * b - cd), RTD_Q16_MUL);
}
#endif

static uint64_t magnitude(const rtd_real_t a) { return a < 0 ? (uint64_t)0 - (uint64_t)(int64_t)a : (uint64_t)a; }
static uint32_t magnitude32(const rtd_real_t a) { return a < 0 ? 0u - (uint32_t)a : (uint32_t)a; }

static rtd_real_t div_by_zero(const rtd_real_t a)
{
    rtd_q16_saturated(RTD_Q16_DIV);
    return a > 0 ? RTD_Q_MAX : a < 0 ? -RTD_Q_MAX : 0;
}

rtd_real_t rtd_q16_div64(const rtd_real_t a, const rtd_real_t b)
{
    if (b == 0) {
        return div_by_zero(a);
    }
    const uint64_t num = magnitude(a) << RTD_Q_FRAC; /* <= 2^55 */
    const uint64_t den = magnitude(b);
    const int64_t q = (int64_t)((num + den / 2) / den); /* nearest, ties away from zero */
    return rtd_q16_sat((a < 0) != (b < 0) ? -q : q, RTD_Q16_DIV);
}

/*
 * The same quotient in 32-bit arithmetic (RTD_Q16_MUL32): the integer part |a| / |b| by one
 * 32-bit division (__aeabi_uidivmod on the M0, no 64-bit one), then the F fraction bits by long
 * division of the remainder, which stays below |b| <= 2^31, so doubling it cannot wrap.
 * Rounding: floor((n + floor(d/2)) / d) = q + (r + floor(d/2) >= d) for n = q d + r.
 */
rtd_real_t rtd_q16_div32(const rtd_real_t a, const rtd_real_t b)
{
    if (b == 0) {
        return div_by_zero(a);
    }
    const int negative = (a < 0) != (b < 0);
    const uint32_t num = magnitude32(a), den = magnitude32(b);
    uint32_t q = num / den, r = num % den;
    if ((q >> (31 - RTD_Q_FRAC)) != 0) { /* q 2^F >= 2^31: beyond the range */
        rtd_q16_saturated(RTD_Q16_DIV);
        return negative ? -RTD_Q_MAX : RTD_Q_MAX;
    }
    for (int i = 0; i < RTD_Q_FRAC / 2; i++) { /* two bits a turn: the loop's own instructions */
        r <<= 1;                                  /* are a third of each turn on the M0 */
        q <<= 2;
        if (r >= den) {
            r -= den;
            q |= 2u;
        }
        r <<= 1;
        if (r >= den) {
            r -= den;
            q |= 1u;
        }
    }
    if (RTD_Q_FRAC % 2 != 0) {
        r <<= 1;
        q <<= 1;
        if (r >= den) {
            r -= den;
            q |= 1u;
        }
    }
    if (r >= den - den / 2u) {
        q++;
    }
    if (q > (uint32_t)RTD_Q_MAX) { /* q <= 2^31; 2^31 itself seems unreachable, but is caught */
        rtd_q16_saturated(RTD_Q16_DIV);
        return negative ? -RTD_Q_MAX : RTD_Q_MAX;
    }
    return negative ? -(rtd_real_t)q : (rtd_real_t)q;
}

/* Digit-by-digit integer square root of a 2^F, then rounded: r^2 + r < n means n > (r + 1/2)^2. */
rtd_real_t rtd_q16_sqrt64(const rtd_real_t a)
{
    if (a < 0) {
        rtd_q16_saturated(RTD_Q16_SQRT);
        return 0;
    }
    uint64_t n = (uint64_t)a << RTD_Q_FRAC; /* <= 2^55 */
    uint64_t r = 0;
    uint64_t bit = (uint64_t)1 << 54;
    while (bit > n) {
        bit >>= 2;
    }
    while (bit != 0) {
        if (n >= r + bit) {
            n -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    if (n > r) {
        r++;
    }
    return (rtd_real_t)r; /* <= sqrt(2^55) < 2^28 */
}

/*
 * The same root in 32-bit arithmetic (RTD_Q16_MUL32). n = x 4^k with x = a 2^(F mod 2) < 2^32
 * and k = floor(F / 2): first the root of x and its remainder x - r^2 by the same digit-by-digit
 * method in 32 bits, then k more digits, one per pair of zero bits, carrying only r and the
 * remainder, which stays at most 2 r < 2^29.
 */
rtd_real_t rtd_q16_sqrt32(const rtd_real_t a)
{
    if (a < 0) {
        rtd_q16_saturated(RTD_Q16_SQRT);
        return 0;
    }
    uint32_t rem = (uint32_t)a << (RTD_Q_FRAC % 2);
    uint32_t r = 0;
    uint32_t bit = (uint32_t)1 << 30;
    while (bit > rem) {
        bit >>= 2;
    }
    while (bit != 0) {
        if (rem >= r + bit) {
            rem -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    for (int k = RTD_Q_FRAC / 2; k > 0; k--) {
        rem <<= 2;
        const uint32_t t = (r << 2) | 1u; /* (2 r + 1)^2 - (2 r)^2: the next digit is a one */
        r <<= 1;
        if (rem >= t) {
            rem -= t;
            r |= 1u;
        }
    }
    if (rem > r) {
        r++;
    }
    return (rtd_real_t)r;
}

/* sin(k pi / 1024) 2^30 rounded, k = 0..512: a quarter wave in Q1.30. Generated by
 *   python3 -c "import math; print([round(math.sin(k*math.pi/1024)*2**30) for k in range(513)])"
 * tests/test_q16.c checks the resulting sine and cosine against libm on a dense grid. */
static const int32_t quarter[513] = {
    0, 3294193, 6588356, 9882456, 13176464, 16470347,
    19764076, 23057618, 26350943, 29644021, 32936819, 36229307,
    39521455, 42813230, 46104602, 49395541, 52686014, 55975992,
    59265442, 62554335, 65842639, 69130324, 72417357, 75703709,
    78989349, 82274245, 85558366, 88841683, 92124163, 95405776,
    98686491, 101966277, 105245103, 108522939, 111799753, 115075515,
    118350194, 121623759, 124896179, 128167423, 131437462, 134706263,
    137973796, 141240030, 144504935, 147768480, 151030634, 154291367,
    157550647, 160808445, 164064728, 167319468, 170572633, 173824192,
    177074115, 180322371, 183568930, 186813762, 190056834, 193298119,
    196537583, 199775198, 203010932, 206244756, 209476638, 212706549,
    215934457, 219160334, 222384147, 225605867, 228825464, 232042906,
    235258165, 238471210, 241682010, 244890535, 248096755, 251300640,
    254502159, 257701283, 260897982, 264092224, 267283981, 270473223,
    273659918, 276844038, 280025552, 283204430, 286380643, 289554160,
    292724951, 295892988, 299058239, 302220676, 305380268, 308536985,
    311690799, 314841679, 317989595, 321134518, 324276419, 327415267,
    330551034, 333683689, 336813204, 339939549, 343062693, 346182609,
    349299266, 352412636, 355522689, 358629395, 361732726, 364832652,
    367929144, 371022173, 374111709, 377197725, 380280190, 383359076,
    386434353, 389505993, 392573967, 395638246, 398698801, 401755603,
    404808624, 407857835, 410903207, 413944711, 416982319, 420016002,
    423045732, 426071480, 429093217, 432110916, 435124548, 438134084,
    441139496, 444140756, 447137835, 450130706, 453119340, 456103710,
    459083786, 462059541, 465030947, 467997976, 470960600, 473918791,
    476872522, 479821764, 482766489, 485706671, 488642281, 491573292,
    494499676, 497421405, 500338453, 503250791, 506158392, 509061229,
    511959275, 514852502, 517740883, 520624391, 523502998, 526376678,
    529245404, 532109148, 534967884, 537821584, 540670223, 543513772,
    546352205, 549185496, 552013618, 554836544, 557654248, 560466703,
    563273883, 566075761, 568872310, 571663506, 574449320, 577229728,
    580004702, 582774218, 585538248, 588296766, 591049748, 593797166,
    596538995, 599275210, 602005783, 604730691, 607449906, 610163404,
    612871159, 615573145, 618269338, 620959711, 623644239, 626322897,
    628995660, 631662503, 634323400, 636978327, 639627258, 642270169,
    644907034, 647537830, 650162530, 652781111, 655393548, 657999816,
    660599890, 663193747, 665781362, 668362709, 670937767, 673506508,
    676068911, 678624950, 681174602, 683717842, 686254647, 688784993,
    691308855, 693826211, 696337036, 698841307, 701339000, 703830092,
    706314559, 708792378, 711263525, 713727978, 716185713, 718636707,
    721080937, 723518380, 725949013, 728372813, 730789757, 733199822,
    735602987, 737999228, 740388522, 742770848, 745146182, 747514503,
    749875788, 752230015, 754577161, 756917205, 759250125, 761575898,
    763894504, 766205919, 768510122, 770807092, 773096806, 775379244,
    777654384, 779922204, 782182683, 784435800, 786681534, 788919863,
    791150767, 793374223, 795590213, 797798714, 799999706, 802193167,
    804379079, 806557419, 808728167, 810891304, 813046808, 815194659,
    817334838, 819467323, 821592095, 823709135, 825818421, 827919934,
    830013654, 832099562, 834177638, 836247863, 838310216, 840364679,
    842411232, 844449856, 846480531, 848503239, 850517961, 852524677,
    854523370, 856514019, 858496606, 860471112, 862437520, 864395810,
    866345964, 868287963, 870221790, 872147426, 874064853, 875974054,
    877875009, 879767701, 881652112, 883528225, 885396022, 887255485,
    889106597, 890949341, 892783698, 894609652, 896427186, 898236282,
    900036924, 901829095, 903612776, 905387953, 907154608, 908912725,
    910662286, 912403276, 914135678, 915859476, 917574653, 919281194,
    920979082, 922668302, 924348837, 926020672, 927683790, 929338177,
    930983817, 932620694, 934248793, 935868098, 937478595, 939080267,
    940673101, 942257081, 943832191, 945398418, 946955747, 948504163,
    950043650, 951574196, 953095785, 954608403, 956112036, 957606670,
    959092290, 960568883, 962036435, 963494932, 964944360, 966384706,
    967815955, 969238095, 970651112, 972054994, 973449725, 974835295,
    976211688, 977578894, 978936898, 980285688, 981625251, 982955574,
    984276646, 985588453, 986890984, 988184225, 989468165, 990742793,
    992008094, 993264059, 994510675, 995747930, 996975812, 998194311,
    999403415, 1000603111, 1001793390, 1002974239, 1004145648, 1005307605,
    1006460100, 1007603122, 1008736660, 1009860704, 1010975242, 1012080264,
    1013175761, 1014261721, 1015338134, 1016404991, 1017462281, 1018509994,
    1019548121, 1020576651, 1021595575, 1022604883, 1023604567, 1024594615,
    1025575020, 1026545772, 1027506862, 1028458280, 1029400018, 1030332067,
    1031254418, 1032167062, 1033069992, 1033963197, 1034846671, 1035720404,
    1036584389, 1037438617, 1038283080, 1039117770, 1039942680, 1040757802,
    1041563127, 1042358649, 1043144360, 1043920252, 1044686319, 1045442553,
    1046188946, 1046925492, 1047652185, 1048369016, 1049075980, 1049773069,
    1050460278, 1051137599, 1051805027, 1052462555, 1053110176, 1053747885,
    1054375676, 1054993543, 1055601479, 1056199480, 1056787540, 1057365653,
    1057933813, 1058492016, 1059040255, 1059578527, 1060106826, 1060625146,
    1061133483, 1061631833, 1062120190, 1062598550, 1063066909, 1063525261,
    1063973603, 1064411931, 1064840240, 1065258526, 1065666786, 1066065015,
    1066453210, 1066831367, 1067199483, 1067557554, 1067905576, 1068243547,
    1068571464, 1068889322, 1069197120, 1069494854, 1069782521, 1070060120,
    1070327646, 1070585099, 1070832474, 1071069770, 1071296985, 1071514117,
    1071721163, 1071918122, 1072104991, 1072281769, 1072448455, 1072605046,
    1072751542, 1072887940, 1073014240, 1073130440, 1073236540, 1073332538,
    1073418433, 1073494225, 1073559913, 1073615496, 1073660973, 1073696345,
    1073721611, 1073736771, 1073741824,
};

/*
 * dy frac 2^-21 rounded, dy < 2^22 (the largest step of the table is 3294193), frac < 2^21: in
 * 64 bits, or (narrow, RTD_Q16_MUL32) in 32 with dy = dh 2^11 + dl, both parts below 2^11, so
 * that each partial product and their sum stay below 2^32.
 */
RTD_Q16_INLINE_ uint32_t lerp(const uint32_t dy, const uint32_t frac, const int narrow)
{
    if (!narrow) {
        return (uint32_t)(((uint64_t)dy * frac + ((uint64_t)1 << 20)) >> 21);
    }
    const uint32_t low = (dy & 0x7FFu) * frac + ((uint32_t)1 << 20);
    return ((dy >> 11) * frac + (low >> 11)) >> 10;
}

/* sin of r 2^-32 turns, 0 <= r <= 2^30 (a quarter turn), in Q1.30: 512 intervals of 2^21,
 * linear interpolation. Interpolation error <= h^2/8 = (pi/1024)^2/8 = 1.2e-6. */
RTD_Q16_INLINE_ uint32_t quarter_sin(const uint32_t r, const int narrow)
{
    const uint32_t i = r >> 21;
    const uint32_t frac = r & 0x1FFFFFu;
    const uint32_t y0 = (uint32_t)quarter[i];
    if (frac == 0) {
        return y0; /* also the end point i = 512 */
    }
    const uint32_t dy = (uint32_t)quarter[i + 1] - y0; /* the sine rises on a quarter wave */
    return y0 + lerp(dy, frac, narrow);
}

/* Q1.30 magnitude to the format, rounded, with its sign. */
static rtd_real_t from_q30(const uint32_t v, const int negative)
{
    const int32_t m = (int32_t)((v + ((uint32_t)1 << (29 - RTD_Q_FRAC))) >> (30 - RTD_Q_FRAC));
    return negative ? -m : m;
}

/* 2^(32 - F) / (2 pi) with 16 more fractional bits: a K 2^-16 is the angle in 2^-32 turns. For
 * F = 16 it is 683565276 (exact 683565275.58); the product stays below 2^63 for F >= 14, and
 * its error, |a| 0.5 2^-48 turns, stays below 8e-7 rad for |angle| <= 1000 rad. */
#define TURNS_K ((int64_t)(281474976710656.0 / (double)(1L << RTD_Q_FRAC) / 6.283185307179586 + 0.5))

/*
 * The phase of a: bits 16..47 of a K + 2^15, modulo 2^32, in 2^-32 turns. The conversion to
 * unsigned is modular, so it is right for negative angles too. Narrow (RTD_Q16_MUL32): the same
 * bits from 16-bit halves, x = xh 2^16 + xl the bits of a and K = kh 2^16 + kl (K < 2^32 for
 * F >= 14): a K = x K - 2^32 K for a < 0, and only bits 16..47 are wanted, so every partial
 * product and sum may wrap modulo 2^32.
 */
RTD_Q16_INLINE_ uint32_t phase_of(const rtd_real_t a, const int narrow)
{
    static const int64_t K = TURNS_K; /* static: folded at compile time, no floating point */
    static const uint32_t kh = (uint32_t)(TURNS_K >> 16), kl = (uint32_t)(TURNS_K & 0xFFFF);
    if (!narrow) {
        const uint64_t t = (uint64_t)((int64_t)a * K) + 0x8000u;
        return (uint32_t)(t >> 16);
    }
    const uint32_t x = (uint32_t)a, xh = x >> 16, xl = x & 0xFFFFu;
    const uint32_t p = ((xh * kh) << 16) + xh * kl + xl * kh + ((xl * kl + 0x8000u) >> 16);
    return a < 0 ? p - (kl << 16) : p;
}

RTD_Q16_INLINE_ void sincos_of(const rtd_real_t a, rtd_real_t *s, rtd_real_t *c, const int narrow)
{
    const uint32_t phase = phase_of(a, narrow);
    const uint32_t quadrant = phase >> 30;
    const uint32_t r = phase & 0x3FFFFFFFu;
    const uint32_t sr = quarter_sin(r, narrow);                         /* sin r */
    const uint32_t cr = quarter_sin((uint32_t)0x40000000u - r, narrow); /* cos r = sin(pi/2 - r) */
    switch (quadrant) {
    case 0: *s = from_q30(sr, 0); *c = from_q30(cr, 0); break;
    case 1: *s = from_q30(cr, 0); *c = from_q30(sr, 1); break;
    case 2: *s = from_q30(sr, 1); *c = from_q30(cr, 1); break;
    default: *s = from_q30(cr, 1); *c = from_q30(sr, 0); break;
    }
}

void rtd_q16_sincos64(const rtd_real_t a, rtd_real_t *s, rtd_real_t *c) { sincos_of(a, s, c, 0); }
void rtd_q16_sincos32(const rtd_real_t a, rtd_real_t *s, rtd_real_t *c) { sincos_of(a, s, c, 1); }

#else
typedef int rtd_q16_not_built_t; /* ISO C wants a non-empty translation unit */
#endif
