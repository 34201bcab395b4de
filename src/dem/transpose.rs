//! Register transposes between structure-of-arrays lanes and records of contiguous f64:
//! 8×8 (AVX-512F) and 4×4 (AVX2), how the vector kernels move a block in and out without
//! gathers. They move bits and compute nothing, so results are those of the scalar copies.

use super::pair_out::BLOCK;

/// The 8×8 matrix of rows `r` transposed in registers: unpack pairs, permute quads, shuffle
/// halves. Moves bits, computes nothing.
#[target_feature(enable = "avx512f")]
#[inline]
fn transpose8(r: [std::arch::x86_64::__m512d; 8]) -> [std::arch::x86_64::__m512d; 8] {
    use std::arch::x86_64::*;
    // t0 = r0[0] r1[0] r0[2] r1[2] r0[4] r1[4] r0[6] r1[6]; t1 the odd lanes; and so on.
    let t0 = _mm512_unpacklo_pd(r[0], r[1]);
    let t1 = _mm512_unpackhi_pd(r[0], r[1]);
    let t2 = _mm512_unpacklo_pd(r[2], r[3]);
    let t3 = _mm512_unpackhi_pd(r[2], r[3]);
    let t4 = _mm512_unpacklo_pd(r[4], r[5]);
    let t5 = _mm512_unpackhi_pd(r[4], r[5]);
    let t6 = _mm512_unpacklo_pd(r[6], r[7]);
    let t7 = _mm512_unpackhi_pd(r[6], r[7]);
    // Lanes 0 and 4 (`lo`), 2 and 6 (`hi`) of four rows; from t1, t3 lanes 1 and 5, 3 and 7.
    let lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
    let hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    let s = [
        _mm512_permutex2var_pd(t0, lo, t2),
        _mm512_permutex2var_pd(t1, lo, t3),
        _mm512_permutex2var_pd(t0, hi, t2),
        _mm512_permutex2var_pd(t1, hi, t3),
    ];
    let u = [
        _mm512_permutex2var_pd(t4, lo, t6),
        _mm512_permutex2var_pd(t5, lo, t7),
        _mm512_permutex2var_pd(t4, hi, t6),
        _mm512_permutex2var_pd(t5, hi, t7),
    ];
    [
        _mm512_shuffle_f64x2::<0x44>(s[0], u[0]),
        _mm512_shuffle_f64x2::<0x44>(s[1], u[1]),
        _mm512_shuffle_f64x2::<0x44>(s[2], u[2]),
        _mm512_shuffle_f64x2::<0x44>(s[3], u[3]),
        _mm512_shuffle_f64x2::<0xEE>(s[0], u[0]),
        _mm512_shuffle_f64x2::<0xEE>(s[1], u[1]),
        _mm512_shuffle_f64x2::<0xEE>(s[2], u[2]),
        _mm512_shuffle_f64x2::<0xEE>(s[3], u[3]),
    ]
}

/// Lanes `k0..k0 + 8` of the eight `rows`, transposed: the record `q` strides after `dst`
/// receives lane k0 + q of rows[0], rows[1], …, rows[7] as eight contiguous f64.
///
/// # Safety
/// The CPU has AVX-512F; `k0 + 8 <= BLOCK`; `dst + q·stride_bytes` is valid for eight f64
/// writes for q < 8.
#[target_feature(enable = "avx512f")]
#[inline]
pub(crate) unsafe fn store_transposed<const N: usize>(
    a: &[[f64; BLOCK]; N],
    rows: [usize; 8],
    k0: usize,
    dst: *mut f64,
    stride_bytes: usize,
) {
    use std::arch::x86_64::*;
    let row = |r: usize| _mm512_loadu_pd(a[rows[r]][k0..k0 + 8].as_ptr());
    let t = transpose8([
        row(0),
        row(1),
        row(2),
        row(3),
        row(4),
        row(5),
        row(6),
        row(7),
    ]);
    for (q, v) in t.into_iter().enumerate() {
        _mm512_storeu_pd(dst.byte_add(q * stride_bytes), v);
    }
}

/// The inverse: lane k0 + q of rows[0], …, rows[7] receives the eight contiguous f64 of the
/// record `q` strides after `src`.
///
/// # Safety
/// The CPU has AVX-512F; `k0 + 8 <= BLOCK`; `src + q·stride_bytes` is valid for eight f64
/// reads for q < 8.
#[target_feature(enable = "avx512f")]
#[inline]
pub(crate) unsafe fn load_transposed<const N: usize>(
    a: &mut [[f64; BLOCK]; N],
    rows: [usize; 8],
    k0: usize,
    src: *const f64,
    stride_bytes: usize,
) {
    use std::arch::x86_64::*;
    let rec = |q: usize| _mm512_loadu_pd(src.byte_add(q * stride_bytes));
    let t = transpose8([
        rec(0),
        rec(1),
        rec(2),
        rec(3),
        rec(4),
        rec(5),
        rec(6),
        rec(7),
    ]);
    for (c, v) in t.into_iter().enumerate() {
        _mm512_storeu_pd(a[rows[c]][k0..k0 + 8].as_mut_ptr(), v);
    }
}

/// The 4×4 matrix of rows `r` transposed in registers: unpack pairs, swap halves.
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn transpose4(r: [std::arch::x86_64::__m256d; 4]) -> [std::arch::x86_64::__m256d; 4] {
    use std::arch::x86_64::*;
    // t0 = r0[0] r1[0] r0[2] r1[2], t1 the odd lanes; t2, t3 the same of r2, r3.
    let t0 = _mm256_unpacklo_pd(r[0], r[1]);
    let t1 = _mm256_unpackhi_pd(r[0], r[1]);
    let t2 = _mm256_unpacklo_pd(r[2], r[3]);
    let t3 = _mm256_unpackhi_pd(r[2], r[3]);
    [
        _mm256_permute2f128_pd::<0x20>(t0, t2),
        _mm256_permute2f128_pd::<0x20>(t1, t3),
        _mm256_permute2f128_pd::<0x31>(t0, t2),
        _mm256_permute2f128_pd::<0x31>(t1, t3),
    ]
}

/// `store_transposed` four lanes wide: the record `q` strides after `dst` receives lane
/// k0 + q of rows[0], …, rows[3] as four contiguous f64.
///
/// # Safety
/// The CPU has AVX2; `k0 + 4 <= BLOCK`; `dst + q·stride_bytes` is valid for four f64 writes
/// for q < 4.
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn store_transposed4<const N: usize>(
    a: &[[f64; BLOCK]; N],
    rows: [usize; 4],
    k0: usize,
    dst: *mut f64,
    stride_bytes: usize,
) {
    use std::arch::x86_64::*;
    let row = |r: usize| _mm256_loadu_pd(a[rows[r]][k0..k0 + 4].as_ptr());
    let t = transpose4([row(0), row(1), row(2), row(3)]);
    for (q, v) in t.into_iter().enumerate() {
        _mm256_storeu_pd(dst.byte_add(q * stride_bytes), v);
    }
}

/// `load_transposed` four lanes wide: lane k0 + q of rows[0], …, rows[3] receives the four
/// contiguous f64 of the record `q` strides after `src`.
///
/// # Safety
/// The CPU has AVX2; `k0 + 4 <= BLOCK`; `src + q·stride_bytes` is valid for four f64 reads
/// for q < 4.
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn load_transposed4<const N: usize>(
    a: &mut [[f64; BLOCK]; N],
    rows: [usize; 4],
    k0: usize,
    src: *const f64,
    stride_bytes: usize,
) {
    use std::arch::x86_64::*;
    let rec = |q: usize| _mm256_loadu_pd(src.byte_add(q * stride_bytes));
    let t = transpose4([rec(0), rec(1), rec(2), rec(3)]);
    for (c, v) in t.into_iter().enumerate() {
        _mm256_storeu_pd(a[rows[c]][k0..k0 + 4].as_mut_ptr(), v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A CPU without `feature` leaves the test nothing to check. Under CI=true that fails
    /// unless the run declared the host without it (`.ci/run` sets `declared`=1 from
    /// /proc/cpuinfo, and says so); elsewhere the test says that it skipped.
    fn cpu_lacks(feature: &str, declared: &str) {
        let ci = std::env::var("CI").is_ok_and(|v| v == "true");
        let excused = std::env::var(declared).is_ok_and(|v| v == "1");
        assert!(
            !ci || excused,
            "CI=true and this CPU has no {feature}: its transposes are untested \
             (set {declared}=1 to declare a host without it)"
        );
        eprintln!("\n*** SKIPPED: this CPU has no {feature} ***\n");
    }

    /// The four-wide transposes against their definition, as the eight-wide ones below.
    #[test]
    fn four_wide_transposes_move_records_and_back() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return cpu_lacks("AVX2", "ROCKFIT_CI_NO_AVX2");
        }
        let mut a = [[0.0f64; BLOCK]; 6];
        for (f, row) in a.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                *v = (f * 1000 + k) as f64;
            }
        }
        for rows in [[0, 1, 2, 3], [5, 3, 0, 4]] {
            for k0 in [0, 4, BLOCK - 4] {
                // Records of 7 f64 (a stride that is no power of two), four written each.
                let mut dst = vec![-1.0f64; 4 * 7];
                // SAFETY: AVX2 checked above; record q spans dst[7q..7q + 4].
                unsafe { store_transposed4(&a, rows, k0, dst.as_mut_ptr(), 7 * 8) };
                for q in 0..4 {
                    for (c, &f) in rows.iter().enumerate() {
                        assert_eq!(dst[7 * q + c], a[f][k0 + q], "record {q}, column {c}");
                    }
                    assert!(dst[7 * q + 4..7 * q + 7].iter().all(|&v| v == -1.0));
                }
                let mut back = [[0.0f64; BLOCK]; 6];
                // SAFETY: as above, four reads per record.
                unsafe { load_transposed4(&mut back, rows, k0, dst.as_ptr(), 7 * 8) };
                for &f in &rows {
                    assert_eq!(back[f][k0..k0 + 4], a[f][k0..k0 + 4], "row {f}");
                }
            }
        }
    }

    /// The register transposes against their definition: stores into records of a stride
    /// that is no power of two, and loads back.
    #[test]
    fn transposes_move_records_and_back() {
        if !std::arch::is_x86_feature_detected!("avx512f") {
            return cpu_lacks("AVX-512F", "ROCKFIT_CI_NO_AVX512F");
        }
        let mut a = [[0.0f64; BLOCK]; 12];
        for (f, row) in a.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                *v = (f * 1000 + k) as f64;
            }
        }
        for rows in [[0, 1, 2, 3, 4, 5, 6, 7], [11, 3, 9, 0, 4, 4, 10, 2]] {
            for k0 in [0, 8, BLOCK - 8] {
                // Records of 11 f64 (a stride that is no power of two), eight written each.
                let mut dst = vec![-1.0f64; 8 * 11];
                // SAFETY: AVX-512F checked above; record q spans dst[11q..11q + 8].
                unsafe { store_transposed(&a, rows, k0, dst.as_mut_ptr(), 11 * 8) };
                for q in 0..8 {
                    for (c, &f) in rows.iter().enumerate() {
                        assert_eq!(dst[11 * q + c], a[f][k0 + q], "record {q}, column {c}");
                    }
                    assert!(dst[11 * q + 8..11 * q + 11].iter().all(|&v| v == -1.0));
                }
                let mut back = [[0.0f64; BLOCK]; 12];
                // SAFETY: as above, eight reads per record.
                unsafe { load_transposed(&mut back, rows, k0, dst.as_ptr(), 11 * 8) };
                for (c, &f) in rows.iter().enumerate() {
                    // A row named twice receives the later column.
                    if rows[c + 1..].contains(&f) {
                        continue;
                    }
                    assert_eq!(back[f][k0..k0 + 8], a[f][k0..k0 + 8], "row {f}");
                }
            }
        }
    }
}
