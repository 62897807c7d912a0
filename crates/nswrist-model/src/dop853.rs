//! Adaptive Dormand–Prince 8(5,3) with its order-7 continuous extension (`DOP853`): the
//! integrator of the continuous-time closed loop.
//!
//! Tableau, error estimator and dense output of Hairer, Nørsett & Wanner, *Solving
//! Ordinary Differential Equations I* (2nd ed.), §II.10, and their code `dop853.f`
//! (the same coefficients as SciPy's `DOP853`). Twelve stages a step, the last of which
//! is f at the new point and the next step's first (FSAL); the error is Hairer's blend
//! of the 5th- and 3rd-order estimates. The three extra stages of the dense output are
//! taken at every accepted step, so the interpolant is always ready and the work does
//! not depend on what the caller reads. Steps are taken one at a time
//! ([`Dop853::step`]) so that a caller can sample the solution on its own grid
//! ([`Dop853::dense`]) while it streams, without storing it.

// The coefficients are written as published (30 digits); the compiler rounds each to the
// nearest f64.
#![allow(clippy::excessive_precision)]

use nalgebra::SVector;
use num_traits::Float;

/// Stages of a step (the 13th, f at the new point, is the next step's first).
const STAGES: usize = 12;
/// Stages including the three of the dense output.
const EXTENDED: usize = 16;

const C: [f64; EXTENDED] = [
    0.0,
    0.052_600_151_958_767_731_878_558_754_448_8,
    0.078_900_227_938_151_597_817_838_131_673_2,
    0.118_350_341_907_227_396_726_757_197_510,
    0.281_649_658_092_772_603_273_242_802_490,
    1.0 / 3.0,
    0.25,
    4.0 / 13.0,
    127.0 / 195.0,
    0.6,
    6.0 / 7.0,
    1.0,
    1.0,
    0.1,
    0.2,
    7.0 / 9.0,
];

/// A row of a tableau from its first entries, as published (zeros written), the rest 0.
const fn row(first: &[f64]) -> [f64; EXTENDED] {
    let mut r = [0.0; EXTENDED];
    let mut j = 0;
    while j < first.len() {
        r[j] = first[j];
        j += 1;
    }
    r
}

/// Row s holds the coefficients of stage s on stages 0..s; row 12 is the 8th-order
/// solution's weights.
const A: [[f64; EXTENDED]; EXTENDED] = [
    [0.0; EXTENDED],
    row(&[5.260_015_195_876_773_187_855_875_444_88e-2]),
    row(&[
        1.972_505_698_453_789_945_445_953_291_83e-2,
        5.917_517_095_361_369_836_337_859_875_49e-2,
    ]),
    row(&[
        2.958_758_547_680_684_918_168_929_937_75e-2,
        0.0,
        8.876_275_643_042_054_754_506_789_813_24e-2,
    ]),
    row(&[
        2.413_651_341_592_666_855_023_697_986_65e-1,
        0.0,
        -8.845_494_793_282_860_853_448_649_627_17e-1,
        9.248_340_032_617_920_031_157_379_665_43e-1,
    ]),
    row(&[
        3.703_703_703_703_703_703_703_703_703_7e-2,
        0.0,
        0.0,
        1.708_286_087_294_738_712_796_044_821_73e-1,
        1.254_676_875_668_224_250_166_918_141_23e-1,
    ]),
    row(&[
        3.710_937_5e-2,
        0.0,
        0.0,
        1.702_522_110_195_440_393_149_780_602_72e-1,
        6.021_653_898_045_596_068_502_193_972_83e-2,
        -1.757_812_5e-2,
    ]),
    row(&[
        3.709_200_011_850_479_271_087_793_198_36e-2,
        0.0,
        0.0,
        1.703_839_257_122_399_938_102_140_547_05e-1,
        1.072_620_304_463_732_846_518_091_991_68e-1,
        -1.531_943_774_862_440_175_279_361_582_36e-2,
        8.273_789_163_814_022_887_584_737_660_02e-3,
    ]),
    row(&[
        6.241_109_587_160_757_171_144_295_778_12e-1,
        0.0,
        0.0,
        -3.360_892_629_446_941_294_068_571_098_25,
        -8.682_193_468_417_260_068_181_898_914_53e-1,
        2.759_209_969_944_670_830_494_156_007_97e1,
        2.015_406_755_047_789_340_861_867_889_79e1,
        -4.348_988_418_106_995_884_773_662_551_44e1,
    ]),
    row(&[
        4.776_625_364_382_643_658_904_339_085_27e-1,
        0.0,
        0.0,
        -2.488_114_619_971_667_641_926_425_864_68,
        -5.902_908_268_368_429_963_714_464_757_43e-1,
        2.123_005_144_818_119_423_472_889_498_97e1,
        1.527_923_363_288_242_358_325_969_229_38e1,
        -3.328_821_096_898_486_291_944_532_655_87e1,
        -2.033_120_170_850_862_613_582_229_285_93e-2,
    ]),
    row(&[
        -9.371_424_300_859_873_257_170_402_165_8e-1,
        0.0,
        0.0,
        5.186_372_428_844_063_708_300_238_532_09,
        1.091_437_348_996_729_578_185_002_546_54,
        -8.149_787_010_746_926_125_139_972_673_57,
        -1.852_006_565_999_695_986_415_661_807_01e1,
        2.273_948_709_935_050_428_189_700_567_34e1,
        2.493_605_552_679_652_389_870_893_967_62,
        -3.046_764_471_898_219_500_382_366_902_2,
    ]),
    row(&[
        2.273_310_147_516_538_207_923_597_684_49,
        0.0,
        0.0,
        -1.053_449_546_673_725_019_840_666_898_79e1,
        -2.000_872_058_224_862_499_096_757_184_44,
        -1.795_893_186_311_879_891_727_659_505_34e1,
        2.794_888_452_941_996_005_084_998_088_37e1,
        -2.858_998_277_135_023_694_740_655_086_74,
        -8.872_856_933_530_629_544_335_492_892_58,
        1.236_056_717_579_430_306_472_662_015_28e1,
        6.433_927_460_157_635_303_559_704_840_46e-1,
    ]),
    row(&[
        5.429_373_411_656_876_223_805_357_663_63e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        4.450_312_892_752_408_881_441_139_505_66,
        1.891_517_899_314_500_383_042_815_990_44,
        -5.801_203_960_010_584_781_467_211_422_7,
        3.111_643_669_578_198_944_089_160_623_7e-1,
        -1.521_609_496_625_160_785_561_788_068_05e-1,
        2.013_654_008_040_303_483_747_765_375_01e-1,
        4.471_061_572_777_259_051_768_855_690_43e-2,
    ]),
    row(&[
        5.616_750_228_304_795_233_929_092_196_81e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        2.535_002_102_166_248_110_887_947_653_33e-1,
        -2.462_390_374_708_024_899_174_414_754_41e-1,
        -1.241_914_232_638_163_604_690_101_406_26e-1,
        1.532_917_982_787_656_973_120_632_268_5e-1,
        8.201_052_295_634_689_884_916_666_020_57e-3,
        7.567_897_660_545_699_761_386_035_895_84e-3,
        -8.298e-3,
    ]),
    row(&[
        3.183_464_816_350_214_050_607_684_732_61e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        2.830_090_967_236_677_552_883_229_614_02e-2,
        5.354_198_830_743_856_762_237_973_843_72e-2,
        -5.492_374_857_139_098_846_465_693_403_06e-2,
        0.0,
        0.0,
        -1.083_473_286_972_493_228_585_093_169_94e-4,
        3.825_710_908_356_584_129_549_201_923_23e-4,
        -3.404_650_086_874_045_608_029_771_144_92e-4,
        1.413_124_436_746_325_002_780_746_183_66e-1,
    ]),
    row(&[
        -4.288_963_015_837_919_234_085_735_386_92e-1,
        0.0,
        0.0,
        0.0,
        0.0,
        -4.697_621_415_361_163_843_144_494_472_06,
        7.683_421_196_062_599_041_842_409_538_78,
        4.068_989_818_397_110_079_702_135_543_31,
        3.567_271_874_552_811_092_706_695_430_21e-1,
        0.0,
        0.0,
        0.0,
        -1.399_024_165_159_014_621_294_180_097_34e-3,
        2.947_514_789_152_772_338_955_627_214_9,
        -9.150_958_472_179_870_010_818_701_871_38,
    ]),
];

/// The 5th-order error estimate's weights (on stages 0..12).
const E5: [f64; STAGES] = [
    0.131_200_449_941_948_807_325_010_299_6e-1,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.122_515_644_637_620_444_072_056_975_3e1,
    -0.495_758_949_657_250_191_521_407_995_2,
    0.166_437_718_245_498_653_696_153_041_5e1,
    -0.350_328_848_749_973_681_688_648_729_0,
    0.334_179_118_713_017_479_029_731_884_1,
    0.819_232_064_851_157_124_657_074_261_3e-1,
    -0.223_553_078_638_862_952_588_442_784_5e-1,
];

/// The 3rd-order estimate: the 8th-order weights minus Hairer's `BHH`.
const E3: [f64; STAGES] = {
    let mut e = [0.0; STAGES];
    let mut j = 0;
    while j < STAGES {
        e[j] = A[12][j];
        j += 1;
    }
    e[0] -= 0.244_094_488_188_976_377_952_755_905_512;
    e[8] -= 0.733_846_688_281_611_857_341_361_741_547;
    e[11] -= 0.220_588_235_294_117_647_058_823_529_412e-1;
    e
};

/// The dense output's coefficients of θ-powers 3..6 on the 16 stages.
const D: [[f64; EXTENDED]; 4] = [
    row(&[
        -0.842_893_827_610_901_286_513_534_911_42e1,
        0.0,
        0.0,
        0.0,
        0.0,
        0.566_714_953_519_377_769_625_317_835_90,
        -0.306_894_994_594_989_169_127_973_047_27e1,
        0.238_466_765_651_206_982_877_281_496_80e1,
        0.211_703_458_244_502_827_671_551_499_46e1,
        -0.871_391_583_777_972_992_067_899_074_90,
        0.224_043_743_026_078_827_585_417_716_50e1,
        0.631_578_778_769_468_818_155_702_492_90,
        -0.889_903_364_513_333_108_206_981_174_00e-1,
        0.181_485_055_208_547_272_566_564_049_62e2,
        -0.919_463_239_247_835_540_004_519_844_36e1,
        -0.443_603_638_759_489_396_643_105_720_00e1,
    ]),
    row(&[
        0.104_275_086_425_791_346_034_131_510_09e2,
        0.0,
        0.0,
        0.0,
        0.0,
        0.242_283_491_775_258_182_884_301_753_19e3,
        0.165_200_451_717_270_281_985_053_948_87e3,
        -0.374_546_754_722_690_202_795_183_121_52e3,
        -0.221_136_668_531_253_060_362_709_385_78e2,
        0.773_343_266_847_226_383_896_038_988_08e1,
        -0.306_740_847_310_893_981_820_612_136_26e2,
        -0.933_213_052_643_022_787_295_672_217_06e1,
        0.156_972_381_217_708_438_861_310_910_75e2,
        -0.311_394_032_195_651_776_772_828_504_11e2,
        -0.935_292_435_884_447_838_657_138_626_64e1,
        0.358_168_414_863_940_837_524_658_985_40e2,
    ]),
    row(&[
        0.199_850_532_420_024_338_209_876_536_17e2,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.387_037_308_749_351_765_551_059_017_42e3,
        -0.189_178_138_195_167_568_828_308_383_28e3,
        0.527_808_159_205_423_649_005_610_166_86e3,
        -0.115_739_025_399_596_301_261_418_711_34e2,
        0.688_123_269_469_630_001_696_669_226_61e1,
        -0.100_060_509_669_108_384_031_838_609_80e1,
        0.777_713_779_805_344_320_928_692_657_40,
        -0.277_820_575_235_350_840_659_320_043_39e1,
        -0.601_966_952_312_641_207_582_673_808_46e2,
        0.843_204_055_066_771_610_181_599_037_84e2,
        0.119_922_911_361_827_893_280_351_300_30e2,
    ]),
    row(&[
        -0.256_939_334_627_037_490_033_125_861_29e2,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.154_189_748_690_236_433_740_539_936_27e3,
        -0.231_529_379_176_045_495_675_360_391_09e3,
        0.357_639_117_910_614_123_782_853_499_10e3,
        0.934_053_241_836_243_100_039_076_917_04e2,
        -0.374_583_231_364_516_331_568_751_393_51e2,
        0.104_099_649_508_962_300_451_472_461_84e3,
        0.298_402_934_266_605_031_233_443_635_79e2,
        -0.435_334_565_900_111_437_544_321_750_58e2,
        0.963_245_539_591_882_829_483_949_506_00e2,
        -0.391_772_616_756_154_391_652_314_861_72e2,
        -0.149_726_836_257_985_625_814_221_252_76e3,
    ]),
];

/// The work of an integration.
///
/// ```
/// # use nalgebra::Vector3;
/// # use nswrist_model::Dop853;
/// // The chain form (eq. 18) under the σ-process's u1 = −k·z1 (k = 0.5), u2 = 0.
/// let mut f = |_t: f64, z: &Vector3<f64>| {
///     Ok::<_, ()>(Vector3::new(-0.5 * z[0], 0.0, -0.5 * z[1] * z[0]))
/// };
/// let z0 = Vector3::new(1.0, 0.5f64.sin(), 0.1);
/// let mut ode = Dop853::new(0.0, z0, 1e-10, 1e-12, 1.0, &mut f).unwrap();
/// while ode.t() < 2.0 {
///     ode.step(2.0, f64::INFINITY, &mut f).unwrap();
/// }
/// // 2 evaluations to start, 11 a tried step, 3 more (dense output) an accepted one.
/// let s = ode.stats();
/// assert!(s.accepted > 0);
/// assert_eq!(s.rhs, 2 + 11 * (s.accepted + s.rejected) + 4 * s.accepted);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OdeStats {
    /// Right-hand-side evaluations.
    pub rhs: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
}

/// Why an adaptive integration stopped.
///
/// ```
/// # use nalgebra::Vector3;
/// # use nswrist_geometry::Euler;
/// # use nswrist_model::{ChainState, Dop853, ModelError, OdeFailure};
/// // Eq. 16 with v = (0.2, 1) rad/s from β = 1.5: β reaches π/2 after 0.07 s, where
/// // the chain form (eq. 17) refuses the state, and the integration says so.
/// let mut f = |_t: f64, x: &Vector3<f64>| {
///     let z = ChainState::from_euler(&Euler::new(x[0], x[1], x[2]))?;
///     Ok(Vector3::new(0.2, 1.0, z.z2 * 0.2))
/// };
/// let x0 = Vector3::new(0.0, 1.5, 0.0);
/// let mut ode = Dop853::new(0.0, x0, 1e-10, 1e-12, 1.0, &mut f).unwrap();
/// let failure = (0..1000).find_map(|_| ode.step(1.0, 1.0, &mut f).err());
/// assert!(matches!(
///     failure,
///     Some(OdeFailure::Rhs(ModelError::BetaOutOfChart { field: "beta", .. }))
/// ));
/// assert!(ode.t() < std::f64::consts::FRAC_PI_2 - 1.5);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OdeFailure<E> {
    /// The right-hand side refused a state.
    Rhs(E),
    /// The step fell below round-off of t (a discontinuity or a stiff region).
    StepTooSmall {
        /// The time reached, s.
        t: f64,
    },
    /// A stage or the error estimate was not finite.
    NonFinite {
        /// The time reached, s.
        t: f64,
    },
}

/// Adaptive DOP853 on an N-dimensional state, one accepted step at a time.
///
/// Error per step (Hairer's): with sᵢ = atol + rtol·max(|xᵢ|, |x̃ᵢ|), e5 and e3 the 5th-
/// and 3rd-order estimates, ‖e‖ = |h|·Σ(e5ᵢ/sᵢ)² / √(N·(Σ(e5ᵢ/sᵢ)² + 0.01·Σ(e3ᵢ/sᵢ)²)) ≤ 1;
/// step factor 0.9·‖e‖^(−1/8) within [0.2, 10] (no growth right after a rejection).
///
/// ```
/// use nalgebra::Vector3;
/// use nswrist_geometry::Euler;
/// use nswrist_model::{Dop853, EulerInput, euler_rates, flow};
/// // Eq. 16 with v held from the paper's start, against its closed-form arc.
/// let (q0, v) = (Euler::new(1.0, 0.5, 0.1), EulerInput::new(-0.5, 1.0));
/// let mut f = |_t: f64, x: &Vector3<f64>| {
///     Ok::<_, ()>(euler_rates(&Euler::new(x[0], x[1], x[2]), v))
/// };
/// let x0 = Vector3::new(q0.alpha, q0.beta, q0.gamma);
/// let mut ode = Dop853::new(0.0, x0, 1e-10, 1e-12, 1.0, &mut f).unwrap();
/// while ode.t() < 1.0 {
///     ode.step(1.0, f64::INFINITY, &mut f).unwrap();
/// }
/// let arc = flow(&q0, v, 1.0);
/// assert!((ode.x()[1] - arc.beta).abs() < 1e-9 && (ode.x()[2] - arc.gamma).abs() < 1e-9);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dop853<const N: usize> {
    rtol: f64,
    atol: f64,
    t: f64,
    x: SVector<f64, N>,
    /// f(t, x) (first same as last).
    f: SVector<f64, N>,
    h: f64,
    /// The last accepted step [t_old, t] and its interpolant's coefficients.
    t_old: f64,
    h_old: f64,
    x_old: SVector<f64, N>,
    cont: [SVector<f64, N>; 7],
    stats: OdeStats,
}

impl<const N: usize> Dop853<N> {
    /// Start at (t0, x0) with tolerances `rtol`, `atol` (both positive); the first step
    /// size is chosen as in Hairer's `HINIT` for order 8, capped by `h_max`.
    ///
    /// # Errors
    /// The right-hand side's error at (t0, x0), or [`OdeFailure::NonFinite`].
    ///
    /// ```
    /// # use nalgebra::Vector3;
    /// # use nswrist_geometry::Euler;
    /// # use nswrist_model::{ChainState, Dop853, ModelError, OdeFailure};
    /// // Eq. 16 through the chain form: the right-hand side refuses |β| ≥ π/2 (eq. 17).
    /// let mut f = |_t: f64, x: &Vector3<f64>| {
    ///     let z = ChainState::from_euler(&Euler::new(x[0], x[1], x[2]))?;
    ///     Ok(Vector3::new(0.2, 1.0, z.z2 * 0.2))
    /// };
    /// let ode = Dop853::new(0.0, Vector3::new(1.0, 0.5, 0.1), 1e-9, 1e-12, 0.1, &mut f).unwrap();
    /// assert_eq!((ode.t(), ode.stats().rhs), (0.0, 2));
    /// assert!(matches!(
    ///     Dop853::new(0.0, Vector3::new(0.0, 1.6, 0.0), 1e-9, 1e-12, 0.1, &mut f),
    ///     Err(OdeFailure::Rhs(ModelError::BetaOutOfChart { field: "beta", .. }))
    /// ));
    /// ```
    pub fn new<E>(
        t0: f64,
        x0: SVector<f64, N>,
        rtol: f64,
        atol: f64,
        h_max: f64,
        f: &mut impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    ) -> Result<Self, OdeFailure<E>> {
        let f0 = f(t0, &x0).map_err(OdeFailure::Rhs)?;
        let scale = |x: &SVector<f64, N>, i: usize| atol + rtol * Float::abs(x[i]);
        let norm = |v: &SVector<f64, N>, x: &SVector<f64, N>| {
            let mut s = 0.0;
            for i in 0..N {
                let r = v[i] / scale(x, i);
                s += r * r;
            }
            Float::sqrt(s / N as f64)
        };
        let (d0, d1) = (norm(&x0, &x0), norm(&f0, &x0));
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min(h_max);
        let x1 = x0 + f0 * h0;
        let f1 = f(t0 + h0, &x1).map_err(OdeFailure::Rhs)?;
        let d2 = norm(&(f1 - f0), &x0) / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            Float::powf(0.01 / d1.max(d2), 1.0 / 8.0)
        };
        let h = (100.0 * h0).min(h1).min(h_max);
        if !h.is_finite() || !f0.iter().all(|v| v.is_finite()) {
            return Err(OdeFailure::NonFinite { t: t0 });
        }
        Ok(Self {
            rtol,
            atol,
            t: t0,
            x: x0,
            f: f0,
            h,
            t_old: t0,
            h_old: 0.0,
            x_old: x0,
            cont: [SVector::zeros(); 7],
            stats: OdeStats {
                rhs: 2,
                ..OdeStats::default()
            },
        })
    }

    /// The time reached, s.
    ///
    /// ```
    /// # use nalgebra::Vector3;
    /// # use nswrist_model::Dop853;
    /// # // The chain form (eq. 18) under u1 = −k·z1 (k = 0.5), u2 = 0: z1 = e^(−kt),
    /// # // and ż3 = z2·ż1 keeps z3 − z2·z1 constant.
    /// # let mut f = |_t: f64, z: &Vector3<f64>| {
    /// #     Ok::<_, ()>(Vector3::new(-0.5 * z[0], 0.0, -0.5 * z[1] * z[0]))
    /// # };
    /// # let z0 = Vector3::new(1.0, 0.5f64.sin(), 0.1);
    /// # let mut ode = Dop853::new(0.0, z0, 1e-10, 1e-12, 1.0, &mut f).unwrap();
    /// while ode.t() < 2.0 {
    ///     ode.step(2.0, f64::INFINITY, &mut f).unwrap();
    /// }
    /// // The last step ends on t_stop, where z1 = e^(−0.5·2).
    /// assert_eq!(ode.t(), 2.0);
    /// assert!((ode.x()[0] - (-1.0f64).exp()).abs() < 1e-10);
    /// ```
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The state at [`Self::t`].
    ///
    /// ```
    /// # use nalgebra::Vector3;
    /// # use nswrist_model::Dop853;
    /// // The chain form (eq. 18) under u1 = −k·z1 (k = 0.5), u2 = 0: z1 = e^(−kt),
    /// // and ż3 = z2·ż1 keeps z3 − z2·z1 constant.
    /// let mut f = |_t: f64, z: &Vector3<f64>| {
    ///     Ok::<_, ()>(Vector3::new(-0.5 * z[0], 0.0, -0.5 * z[1] * z[0]))
    /// };
    /// let z0 = Vector3::new(1.0, 0.5f64.sin(), 0.1);
    /// let mut ode = Dop853::new(0.0, z0, 1e-10, 1e-12, 1.0, &mut f).unwrap();
    /// while ode.t() < 3.0 {
    ///     ode.step(3.0, f64::INFINITY, &mut f).unwrap();
    /// }
    /// let z = ode.x();
    /// assert!((z[2] - z[1] * z[0] - (z0[2] - z0[1] * z0[0])).abs() < 1e-10);
    /// ```
    pub fn x(&self) -> &SVector<f64, N> {
        &self.x
    }

    /// The rate f(t, x) at [`Self::t`] (the next step's first stage).
    ///
    /// ```
    /// # use nalgebra::Vector3;
    /// # use nswrist_model::Dop853;
    /// # // The chain form (eq. 18) under u1 = −k·z1 (k = 0.5), u2 = 0: z1 = e^(−kt),
    /// # // and ż3 = z2·ż1 keeps z3 − z2·z1 constant.
    /// # let mut f = |_t: f64, z: &Vector3<f64>| {
    /// #     Ok::<_, ()>(Vector3::new(-0.5 * z[0], 0.0, -0.5 * z[1] * z[0]))
    /// # };
    /// # let z0 = Vector3::new(1.0, 0.5f64.sin(), 0.1);
    /// # let mut ode = Dop853::new(0.0, z0, 1e-10, 1e-12, 1.0, &mut f).unwrap();
    /// ode.step(1.0, f64::INFINITY, &mut f).unwrap();
    /// // ż1 = u1 = −0.5·z1 at the point reached, to the bit.
    /// assert_eq!(*ode.rate(), f(ode.t(), ode.x()).unwrap());
    /// assert_eq!(ode.rate()[0], -0.5 * ode.x()[0]);
    /// ```
    pub fn rate(&self) -> &SVector<f64, N> {
        &self.f
    }

    /// The work so far: 2 right-hand sides to start, then 11 a tried step and 3 more an
    /// accepted one (its dense output).
    ///
    /// ```
    /// # use nalgebra::Vector3;
    /// # use nswrist_model::Dop853;
    /// # // The chain form (eq. 18) under u1 = −k·z1 (k = 0.5), u2 = 0: z1 = e^(−kt),
    /// # // and ż3 = z2·ż1 keeps z3 − z2·z1 constant.
    /// # let mut f = |_t: f64, z: &Vector3<f64>| {
    /// #     Ok::<_, ()>(Vector3::new(-0.5 * z[0], 0.0, -0.5 * z[1] * z[0]))
    /// # };
    /// # let z0 = Vector3::new(1.0, 0.5f64.sin(), 0.1);
    /// # let mut ode = Dop853::new(0.0, z0, 1e-10, 1e-12, 1.0, &mut f).unwrap();
    /// assert_eq!(ode.stats().rhs, 2);
    /// // A tolerance 10⁴ times tighter takes more accepted steps over the same 2 s.
    /// let mut tight = Dop853::new(0.0, z0, 1e-14, 1e-16, 1.0, &mut f).unwrap();
    /// for ode in [&mut ode, &mut tight] {
    ///     while ode.t() < 2.0 {
    ///         ode.step(2.0, f64::INFINITY, &mut f).unwrap();
    ///     }
    /// }
    /// assert!(tight.stats().accepted > ode.stats().accepted);
    /// ```
    pub fn stats(&self) -> OdeStats {
        self.stats
    }

    /// The order-7 interpolant of the last accepted step at `t` in [t_old, t]; the
    /// current state if no step has been taken.
    ///
    /// ```
    /// # use nalgebra::Vector3;
    /// # use nswrist_model::Dop853;
    /// # // The chain form (eq. 18) under u1 = −k·z1 (k = 0.5), u2 = 0: z1 = e^(−kt),
    /// # // and ż3 = z2·ż1 keeps z3 − z2·z1 constant.
    /// # let mut f = |_t: f64, z: &Vector3<f64>| {
    /// #     Ok::<_, ()>(Vector3::new(-0.5 * z[0], 0.0, -0.5 * z[1] * z[0]))
    /// # };
    /// # let z0 = Vector3::new(1.0, 0.5f64.sin(), 0.1);
    /// # let mut ode = Dop853::new(0.0, z0, 1e-10, 1e-12, 1.0, &mut f).unwrap();
    /// assert_eq!(ode.dense(0.3), z0); // no step yet
    /// ode.step(10.0, f64::INFINITY, &mut f).unwrap();
    /// // Halfway through the step, the interpolant against z1 = e^(−0.5·t).
    /// let t = 0.5 * ode.t();
    /// assert!((ode.dense(t)[0] - (-0.5 * t).exp()).abs() < 1e-10);
    /// ```
    pub fn dense(&self, t: f64) -> SVector<f64, N> {
        if self.h_old == 0.0 {
            return self.x;
        }
        let s = (t - self.t_old) / self.h_old;
        let s1 = 1.0 - s;
        let c = &self.cont;
        let inner = c[4] + (c[5] + c[6] * s) * s1;
        let inner = c[2] + (c[3] + inner * s) * s1;
        self.x_old + (c[0] + (c[1] + inner * s) * s1) * s
    }

    /// Take one accepted step, no longer than `h_max` and not past `t_stop`.
    ///
    /// # Errors
    /// The right-hand side's error, a step below round-off, or a non-finite stage.
    ///
    /// ```
    /// # use nalgebra::Vector3;
    /// # use nswrist_model::Dop853;
    /// # // The chain form (eq. 18) under u1 = −k·z1 (k = 0.5), u2 = 0: z1 = e^(−kt),
    /// # // and ż3 = z2·ż1 keeps z3 − z2·z1 constant.
    /// # let mut f = |_t: f64, z: &Vector3<f64>| {
    /// #     Ok::<_, ()>(Vector3::new(-0.5 * z[0], 0.0, -0.5 * z[1] * z[0]))
    /// # };
    /// # let z0 = Vector3::new(1.0, 0.5f64.sin(), 0.1);
    /// # let mut ode = Dop853::new(0.0, z0, 1e-10, 1e-12, 1.0, &mut f).unwrap();
    /// ode.step(10.0, 1e-3, &mut f).unwrap(); // h_max = 1 ms
    /// assert!(ode.t() > 0.0 && ode.t() <= 1e-3);
    /// ode.step(0.0015, 1.0, &mut f).unwrap(); // t_stop = 1.5 ms
    /// assert_eq!(ode.t(), 0.0015);
    /// ```
    pub fn step<E>(
        &mut self,
        t_stop: f64,
        h_max: f64,
        f: &mut impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
    ) -> Result<(), OdeFailure<E>> {
        let mut rejected_last = false;
        let mut k = [SVector::<f64, N>::zeros(); EXTENDED];
        loop {
            let mut h = self.h.min(h_max);
            if self.t + h >= t_stop {
                h = t_stop - self.t;
            }
            if h <= 16.0 * f64::EPSILON * Float::abs(self.t).max(1e-300) {
                return Err(OdeFailure::StepTooSmall { t: self.t });
            }
            k[0] = self.f;
            for s in 1..STAGES {
                let xs = self.stage_point(&k, s, h);
                k[s] = f(self.t + C[s] * h, &xs).map_err(OdeFailure::Rhs)?;
            }
            self.stats.rhs += STAGES - 1;
            let x_new = self.stage_point(&k, STAGES, h);
            let (mut e5, mut e3) = (0.0, 0.0);
            for i in 0..N {
                let sc = self.atol + self.rtol * Float::abs(self.x[i]).max(Float::abs(x_new[i]));
                let (mut a, mut b) = (0.0, 0.0);
                for (s, ks) in k.iter().take(STAGES).enumerate() {
                    a += E5[s] * ks[i];
                    b += E3[s] * ks[i];
                }
                e5 += (a / sc) * (a / sc);
                e3 += (b / sc) * (b / sc);
            }
            let denominator = e5 + 0.01 * e3;
            let err = if denominator > 0.0 {
                Float::abs(h) * e5 / Float::sqrt(denominator * N as f64)
            } else {
                0.0
            };
            if !err.is_finite() || !x_new.iter().all(|v| v.is_finite()) {
                return Err(OdeFailure::NonFinite { t: self.t });
            }
            let factor = (0.9 * Float::powf(err.max(1e-10), -1.0 / 8.0)).clamp(0.2, 10.0);
            if err <= 1.0 {
                k[STAGES] = f(self.t + h, &x_new).map_err(OdeFailure::Rhs)?;
                for s in STAGES + 1..EXTENDED {
                    let xs = self.stage_point(&k, s, h);
                    k[s] = f(self.t + C[s] * h, &xs).map_err(OdeFailure::Rhs)?;
                }
                self.stats.rhs += 1 + (EXTENDED - STAGES - 1);
                let f_new = k[STAGES];
                let delta = x_new - self.x;
                let mut cont = [SVector::<f64, N>::zeros(); 7];
                cont[0] = delta;
                cont[1] = self.f * h - delta;
                cont[2] = delta * 2.0 - (f_new + self.f) * h;
                for (c, row) in cont[3..].iter_mut().zip(&D) {
                    for (ks, &d) in k.iter().zip(row) {
                        if d != 0.0 {
                            *c += ks * (h * d);
                        }
                    }
                }
                self.cont = cont;
                self.x_old = self.x;
                self.t_old = self.t;
                self.h_old = h;
                self.t += h;
                self.x = x_new;
                self.f = f_new;
                self.stats.accepted += 1;
                self.h = if rejected_last {
                    h * factor.min(1.0)
                } else {
                    h * factor
                };
                return Ok(());
            }
            self.stats.rejected += 1;
            rejected_last = true;
            self.h = h * factor.min(1.0);
        }
    }

    /// x + h·Σⱼ A[s][j]·kⱼ over the stages before s.
    fn stage_point(&self, k: &[SVector<f64, N>; EXTENDED], s: usize, h: f64) -> SVector<f64, N> {
        let mut xs = self.x;
        for (kj, &a) in k.iter().zip(&A[s]).take(s) {
            if a != 0.0 {
                xs += kj * (h * a);
            }
        }
        xs
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Vector1, Vector2};

    use super::*;

    /// Accepted and rejected steps allowed to one test run.
    const STEP_BUDGET: usize = 20_000;

    fn integrate<const N: usize>(
        x0: SVector<f64, N>,
        t_end: f64,
        rtol: f64,
        mut f: impl FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
    ) -> Dop853<N> {
        let mut g = |t: f64, x: &SVector<f64, N>| Ok::<_, ()>(f(t, x));
        let mut ode = Dop853::new(0.0, x0, rtol, rtol * 1e-3, t_end, &mut g).unwrap();
        while ode.t() < t_end {
            ode.step(t_end, f64::INFINITY, &mut g).unwrap();
            let s = ode.stats();
            assert!(s.accepted + s.rejected < STEP_BUDGET, "{s:?}");
        }
        ode
    }

    /// The tableau's own conditions: each stage's row sums to its node, the weights to 1,
    /// both error estimators to 0 (exact for constant f), and the dense output's
    /// higher coefficients vanish on constant f.
    #[test]
    fn tableau_conditions() {
        for s in 1..EXTENDED {
            let sum: f64 = A[s][..s].iter().sum();
            assert!((sum - C[s]).abs() < 1e-14, "row {s}: {sum} vs {}", C[s]);
        }
        assert!((A[12][..STAGES].iter().sum::<f64>() - 1.0).abs() < 1e-14);
        assert!(E5.iter().sum::<f64>().abs() < 1e-14);
        assert!(E3.iter().sum::<f64>().abs() < 1e-14);
        for row in &D {
            assert!(
                row.iter().sum::<f64>().abs() < 1e-11,
                "{}",
                row.iter().sum::<f64>()
            );
        }
        // Order conditions Σ bᵢ cᵢ^(q−1) = 1/q for q = 1..8 (the quadrature ones).
        for q in 1..=8 {
            let sum: f64 = (0..STAGES).map(|i| A[12][i] * C[i].powi(q - 1)).sum();
            assert!((sum - 1.0 / f64::from(q)).abs() < 1e-13, "q {q}: {sum}");
        }
    }

    #[test]
    fn harmonic_oscillator_to_the_tolerance_with_an_order_seven_interpolant() {
        let f = |_t: f64, x: &Vector2<f64>| Vector2::new(x[1], -x[0]);
        let ode = integrate(Vector2::new(1.0, 0.0), 10.0, 1e-10, f);
        let err = (ode.x()[0] - 10f64.cos()).abs() + (ode.x()[1] + 10f64.sin()).abs();
        assert!(err < 1e-8, "{err:e}");
        // Inside the last step, the interpolant is as good as the steps.
        let t = 0.5 * (ode.t_old + ode.t());
        let d = ode.dense(t);
        assert!(
            (d[0] - t.cos()).abs() < 1e-8,
            "{:e}",
            (d[0] - t.cos()).abs()
        );
        assert_eq!(ode.dense(ode.t()), *ode.x());
        assert_eq!(ode.dense(ode.t_old), ode.x_old);
        assert!(ode.stats().accepted < 60, "{:?}", ode.stats());
    }

    /// The error follows the tolerance (about tol^(8/8) per decade), and a tighter
    /// tolerance takes more steps.
    #[test]
    fn tolerance_proportionality() {
        let f = |t: f64, x: &Vector1<f64>| Vector1::new(-2.0 * t * x[0]);
        let exact = (-9f64).exp();
        let run = |rtol: f64| {
            let ode = integrate(Vector1::new(1.0), 3.0, rtol, f);
            ((ode.x()[0] - exact).abs(), ode.stats().rhs)
        };
        let (e6, n6) = run(1e-6);
        let (e10, n10) = run(1e-10);
        assert!(e10 < e6 * 1e-2, "{e6:e} {e10:e}");
        assert!(e10 < 1e-11, "{e10:e}");
        assert!(n10 > n6);
        let s = integrate(Vector1::new(1.0), 3.0, 1e-10, f).stats();
        assert_eq!(s.rhs, 2 + 11 * (s.accepted + s.rejected) + 4 * s.accepted);
    }

    /// The dense output between the steps of a run matches the closed form at every
    /// point of a fine grid, far inside each step.
    #[test]
    fn dense_output_between_steps() {
        let f = |_t: f64, x: &Vector2<f64>| Vector2::new(x[1], -x[0]);
        let mut g = |t: f64, x: &Vector2<f64>| Ok::<_, ()>(f(t, x));
        let mut ode = Dop853::new(0.0, Vector2::new(1.0, 0.0), 1e-10, 1e-13, 10.0, &mut g).unwrap();
        let mut worst = 0.0f64;
        let mut i = 1;
        while ode.t() < 10.0 {
            ode.step(10.0, f64::INFINITY, &mut g).unwrap();
            while f64::from(i) * 0.01 <= ode.t() {
                let t = f64::from(i) * 0.01;
                worst = worst.max((ode.dense(t)[0] - t.cos()).abs());
                i += 1;
            }
        }
        assert!(worst < 1e-8, "{worst:e}");
        assert!(ode.stats().accepted < 60);
    }

    /// The continuous extension is of order 7: one step of ẋ = 7t⁶ (an integrand the
    /// 8th-order weights integrate exactly) has the interpolant x(t) = t⁷ to round-off
    /// everywhere inside the step, every one of its seven coefficients taking part.
    #[test]
    fn dense_output_is_exact_for_a_seventh_degree_solution() {
        let mut f = |t: f64, _x: &Vector1<f64>| Ok::<_, ()>(Vector1::new(7.0 * t.powi(6)));
        // Tolerances loose enough to take the whole interval in one step.
        let mut ode = Dop853::new(0.0, Vector1::new(0.0), 1e3, 1e3, 1.0, &mut f).unwrap();
        ode.h = 1.0;
        ode.step(1.0, 1.0, &mut f).unwrap();
        assert_eq!(ode.t(), 1.0);
        assert!((ode.x()[0] - 1.0).abs() < 1e-14, "{}", ode.x()[0]);
        for i in 0..=20 {
            let t = f64::from(i) / 20.0;
            let d = ode.dense(t)[0];
            assert!((d - t.powi(7)).abs() < 1e-13, "t {t}: {d} vs {}", t.powi(7));
        }
        // The same from t = 0.5 in one step of 0.5: the dense stages are taken at
        // t + c·h, which neither t = 0, h = 1 nor the even integrand could tell from t − c·h
        // or t + c/h.
        let mut ode =
            Dop853::new(0.5, Vector1::new(0.5f64.powi(7)), 1e3, 1e3, 0.5, &mut f).unwrap();
        ode.h = 0.5;
        ode.step(1.0, 1.0, &mut f).unwrap();
        assert_eq!(ode.t(), 1.0);
        for i in 0..=20 {
            let t = 0.5 + f64::from(i) / 40.0;
            let d = ode.dense(t)[0];
            assert!((d - t.powi(7)).abs() < 1e-13, "t {t}: {d} vs {}", t.powi(7));
        }
    }

    #[test]
    fn failures_are_reported() {
        let mut bad = |_t: f64, x: &Vector1<f64>| {
            if x[0] > 2.0 {
                Err("too big")
            } else {
                Ok(Vector1::new(x[0]))
            }
        };
        let mut ode = Dop853::new(0.0, Vector1::new(1.0), 1e-8, 1e-10, 5.0, &mut bad).unwrap();
        let mut failure = None;
        while ode.t() < 5.0 {
            if let Err(e) = ode.step(5.0, f64::INFINITY, &mut bad) {
                failure = Some(e);
                break;
            }
        }
        assert!(
            matches!(failure, Some(OdeFailure::Rhs("too big"))),
            "{failure:?}"
        );
        let mut nan = |_t: f64, _x: &Vector1<f64>| Ok::<_, ()>(Vector1::new(f64::NAN));
        assert!(matches!(
            Dop853::new(0.0, Vector1::new(1.0), 1e-8, 1e-10, 5.0, &mut nan),
            Err(OdeFailure::NonFinite { .. })
        ));
    }

    /// ẋ = 0: every stage is zero, so both error sums are exactly zero; the step is
    /// accepted with error 0 (not 0/0), and the state stays put.
    #[test]
    fn a_resting_state_has_no_error_and_is_accepted() {
        let mut rest = |_t: f64, _x: &Vector1<f64>| Ok::<_, ()>(Vector1::new(0.0));
        let mut ode = Dop853::new(0.0, Vector1::new(0.3), 1e-8, 1e-10, 0.5, &mut rest).unwrap();
        ode.step(1.0, f64::INFINITY, &mut rest).unwrap();
        assert!(
            ode.t() > 0.0 && ode.x()[0] == 0.3,
            "{} {}",
            ode.t(),
            ode.x()[0]
        );
        assert_eq!(ode.stats().rejected, 0);
    }

    /// A state that overflows is refused even where its error estimate is finite: with
    /// x_new infinite the scale atol + rtol·|x_new| is infinite and the error 0.
    #[test]
    fn a_state_that_overflows_is_refused() {
        let mut huge = |_t: f64, _x: &Vector1<f64>| Ok::<_, ()>(Vector1::new(1e308));
        let mut ode = Dop853::new(0.0, Vector1::new(1.7e308), 1e-8, 1e-10, 1.0, &mut huge).unwrap();
        let e = ode.step(10.0, f64::INFINITY, &mut huge).unwrap_err();
        assert!(matches!(e, OdeFailure::NonFinite { .. }), "{e:?}");
    }

    /// One step of ẋ = λx against the error norm and step-size rule of Hairer, Nørsett
    /// and Wanner (§II.10, DOP853), computed here from the tableau: the stages by forward
    /// substitution, err = |h|·e5 / √((e5 + 0.01·e3)·N) with e5, e3 the squared scaled
    /// error sums, then h ← h·clamp(0.9·err^(−1/8), 0.2, 10).
    #[test]
    fn the_first_step_follows_the_error_norm_and_the_step_rule() {
        let (lambda, x0, rtol, atol) = (-0.7, 1.0, 1e-8, 1e-10);
        let mut g = |_t: f64, x: &Vector1<f64>| Ok::<_, ()>(x * lambda);
        let mut ode = Dop853::new(0.0, Vector1::new(x0), rtol, atol, 1.0, &mut g).unwrap();
        // A first step long enough that the rule is not clamped (the start's is cautious).
        ode.h = 0.4;
        let h = ode.h;
        let mut k = [0.0; STAGES + 1];
        let mut points = [0.0; STAGES + 1];
        for s in 0..=STAGES {
            let xs = x0 + h * (0..s).map(|j| A[s][j] * k[j]).sum::<f64>();
            points[s] = xs;
            if s < STAGES {
                k[s] = lambda * xs;
            }
        }
        let x_new = points[STAGES];
        let sc = atol + rtol * x0.abs().max(x_new.abs());
        let a: f64 = (0..STAGES).map(|s| E5[s] * k[s]).sum::<f64>() / sc;
        let b: f64 = (0..STAGES).map(|s| E3[s] * k[s]).sum::<f64>() / sc;
        let (e5, e3) = (a * a, b * b);
        let err = h.abs() * e5 / ((e5 + 0.01 * e3) * 1.0).sqrt();
        assert!(err > 1e-6 && err < 1.0, "{err}");
        let factor = 0.9 * err.powf(-1.0 / 8.0);
        assert!(factor > 0.2 && factor < 10.0, "{factor}");
        ode.step(1.0, f64::INFINITY, &mut g).unwrap();
        assert_eq!(ode.stats().accepted, 1);
        assert!(
            (ode.x()[0] - x_new).abs() <= 1e-15,
            "{} vs {x_new}",
            ode.x()[0]
        );
        // The error sums cancel (Σ E·k over nearly equal stages), so this order of the
        // sums and the step's agree to about 1e-8 relative (5e-9 seen): 1e-6 allows that,
        // while a wrong norm or exponent moves h by percents or more.
        assert!(
            (ode.h / (h * factor) - 1.0).abs() < 1e-6,
            "{} vs {}",
            ode.h,
            h * factor
        );
    }

    fn rotation(x: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(-0.3 * x[0] - 2.0 * x[1], 2.0 * x[0] - 0.3 * x[1])
    }

    /// A step never passes `t_stop`: it ends on it when the natural step is longer.
    #[test]
    fn a_step_ends_on_t_stop() {
        let mut g = |_: f64, x: &Vector2<f64>| Ok::<_, ()>(rotation(x));
        let mut ode = Dop853::new(0.0, Vector2::new(1.0, 0.0), 1e-6, 1e-9, 1.0, &mut g).unwrap();
        ode.step(1e-4, 1.0, &mut g).unwrap();
        assert_eq!(ode.t(), 1e-4);
        ode.step(1.0, 1.0, &mut g).unwrap();
        assert!(ode.t() > 1e-4 && ode.t() <= 1.0, "{}", ode.t());
    }

    /// Steps to `t_end` on a linear system, returning the stats and the end state.
    fn linear_run<const N: usize>(
        x0: SVector<f64, N>,
        atol: f64,
        f: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    ) -> (OdeStats, SVector<f64, N>) {
        let mut g = |_: f64, x: &SVector<f64, N>| Ok::<_, ()>(f(x));
        let mut ode = Dop853::new(0.0, x0, 1e-8, atol, 1.0, &mut g).unwrap();
        for _ in 0..STEP_BUDGET {
            if ode.t() >= 10.0 {
                break;
            }
            ode.step(10.0, 1.0, &mut g).unwrap();
        }
        assert_eq!(ode.t(), 10.0);
        (ode.stats(), *ode.x())
    }

    /// The error control is relative: scaling a linear problem and atol by a power of 2
    /// scales every number exactly, so the steps are the same and the end state scales.
    #[test]
    fn the_error_control_is_scale_invariant() {
        let s = 2f64.powi(20);
        let x0 = Vector2::new(1.0, 0.0);
        let (a, xa) = linear_run(x0, 1e-11, rotation);
        let (b, xb) = linear_run(x0 * s, 1e-11 * s, rotation);
        assert_eq!(a, b);
        assert_eq!(xa * s, xb);
    }

    /// The error norm is the RMS over the components: a system of two identical copies
    /// takes the steps of one copy.
    #[test]
    fn the_error_norm_is_a_mean_over_components() {
        let (one, x1) = linear_run(Vector1::new(1.0), 1e-11, |x| x * -0.7);
        let (two, x2) = linear_run(Vector2::new(1.0, 1.0), 1e-11, |x| x * -0.7);
        assert_eq!(one, two);
        assert_eq!((x1[0], x1[0]), (x2[0], x2[1]));
    }

    /// Integrate to `t_end`, asserting after every step that needed a rejection that the
    /// next step is no longer than it (the step-size control of Hairer, Nørsett & Wanner,
    /// §II.4: h·min(factor, 1)). Returns (such steps, those of them that shrank).
    fn retries_to<const N: usize>(
        ode: &mut Dop853<N>,
        t_end: f64,
        g: &mut impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, ()>,
    ) -> (usize, usize) {
        let (mut retries, mut shrunk) = (0, 0);
        for _ in 0..STEP_BUDGET {
            if ode.t() >= t_end {
                break;
            }
            let before = ode.stats().rejected;
            ode.step(t_end, 1.0, g).unwrap();
            if ode.stats().rejected > before && ode.t() < t_end {
                let (t, h, h_old) = (ode.t(), ode.h, ode.h_old);
                assert!(h <= h_old, "t = {t}: {h} after {h_old}");
                retries += 1;
                shrunk += usize::from(h < h_old);
            }
        }
        assert!(ode.t() >= t_end);
        (retries, shrunk)
    }

    /// No growth right after a rejection: at the jump of ẋ = sign(1 − t) rejections occur.
    #[test]
    fn no_growth_right_after_a_rejection() {
        let mut g =
            |t: f64, _: &Vector1<f64>| Ok::<_, ()>(Vector1::new(if t < 1.0 { 1.0 } else { -1.0 }));
        let mut ode = Dop853::new(0.0, Vector1::new(0.0), 1e-10, 1e-13, 1.0, &mut g).unwrap();
        assert!(retries_to(&mut ode, 2.0, &mut g).0 > 0);
    }

    /// After a rejection the accepted step's own factor, when below 1, shrinks the next
    /// step: on Van der Pol's oscillator (μ = 5) the error estimate scales as h⁸, so a
    /// retry lands near err = 0.9⁸ and its factor near 1, on both sides; some must shrink.
    #[test]
    fn an_accepted_retry_with_a_factor_below_one_shrinks_the_next_step() {
        let mu = 5.0;
        let mut g = |_: f64, x: &nalgebra::Vector2<f64>| {
            let (p, v) = (x[0], x[1]);
            Ok::<_, ()>(nalgebra::Vector2::new(v, mu * (1.0 - p * p) * v - p))
        };
        let x0 = nalgebra::Vector2::new(2.0, 0.0);
        let mut ode = Dop853::new(0.0, x0, 1e-9, 1e-12, 1.0, &mut g).unwrap();
        let (retries, shrunk) = retries_to(&mut ode, 30.0, &mut g);
        assert!(shrunk > 0 && retries > shrunk, "{shrunk} of {retries}");
    }
}
