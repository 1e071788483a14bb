//! The hot stages compiled twice: for the baseline x86-64 that every release binary (and the
//! FMU) must run on, and for x86-64-v3 (AVX2, BMI, FMA: x86 CPUs since about 2015), chosen
//! once per process by what the CPU reports. The v3 code is the same arithmetic in the same
//! order (Rust never fuses a multiply and an add unless asked, and never reorders a sum), so
//! both give the same results bit for bit; it only encodes them in fewer instructions
//! (three-operand forms, wider moves). `GSA_CPU=baseline` in the environment keeps the
//! baseline code, to compare the two.

/// `fn $here`: the function `$f`, generic or not (it must be `#[inline(always)]`), in the
/// build for this CPU. On x86-64 `$f` is compiled a second time inside, for x86-64-v3, its body inlined
/// whole, and that one runs where [`v3`] holds.
macro_rules! compile_for_v3 {
    ($(#[$m:meta])* $vis:vis fn $here:ident = $f:ident $(<$g:ident: $bound:path>)? ($($a:ident: $t:ty),*) -> $r:ty) => {
        $(#[$m])*
        $vis fn $here $(<$g: $bound>)? ($($a: $t),*) -> $r {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2,bmi1,bmi2,fma,lzcnt,movbe,popcnt,f16c")]
                unsafe fn v3 $(<$g: $bound>)? ($($a: $t),*) -> $r {
                    $f($($a),*)
                }
                if $crate::dem::cpu::v3() {
                    // SAFETY: v3() found every feature this build is compiled for.
                    return unsafe { v3($($a),*) };
                }
            }
            $f($($a),*)
        }
    };
}
pub(crate) use compile_for_v3;

/// `fn $name`: `$here::<V4>` (four lanes in an AVX register) compiled for x86-64-v3 where
/// [`v3`] holds, else `$here::<F4>` (four lanes in an array of f64): the lane code the
/// solver, the tests along a normal and the free rotation run, the same bits either way.
macro_rules! lanes_for_v3 {
    ($(#[$m:meta])* $vis:vis fn $name:ident($($a:ident: $t:ty),*) $(-> $r:ty)? = $here:ident) => {
        $(#[$m])*
        $vis fn $name($($a: $t),*) $(-> $r)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2,bmi1,bmi2,fma,lzcnt,movbe,popcnt,f16c")]
                unsafe fn v3($($a: $t),*) $(-> $r)? {
                    $here::<$crate::dem::avx::V4>($($a),*)
                }
                if $crate::dem::cpu::v3() {
                    // SAFETY: v3() found every feature this build is compiled for.
                    return unsafe { v3($($a),*) };
                }
            }
            $here::<$crate::dem::lanes::F4>($($a),*)
        }
    };
}
pub(crate) use lanes_for_v3;

/// Which build of the hot stages runs in this process: "x86-64-v3" or "baseline".
pub fn kernels() -> &'static str {
    if v3() { "x86-64-v3" } else { "baseline" }
}

/// Whether the v3 code runs here (the features [`compile_for_v3`] enables): read once.
#[cfg(target_arch = "x86_64")]
pub(crate) fn v3() -> bool {
    static V3: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *V3.get_or_init(|| {
        let asked_off = std::env::var("GSA_CPU").is_ok_and(|v| v == "baseline");
        !asked_off
            && std::is_x86_feature_detected!("avx2")
            && std::is_x86_feature_detected!("bmi1")
            && std::is_x86_feature_detected!("bmi2")
            && std::is_x86_feature_detected!("fma")
            && std::is_x86_feature_detected!("lzcnt")
            && std::is_x86_feature_detected!("movbe")
            && std::is_x86_feature_detected!("popcnt")
            && std::is_x86_feature_detected!("f16c")
    })
}

/// Whether the v3 code runs here (never off x86-64).
#[cfg(not(target_arch = "x86_64"))]
pub(crate) fn v3() -> bool {
    false
}
