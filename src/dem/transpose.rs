//! 8×8 register transposes (AVX-512F) between structure-of-arrays lanes and records of
//! eight contiguous f64: how the vector kernels move a block in and out without gathers.
//! They move bits and compute nothing, so results are those of the scalar copies.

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

#[cfg(test)]
mod tests {
    use super::*;

    /// The register transposes against their definition: stores into records of a stride
    /// that is no power of two, and loads back.
    #[test]
    fn transposes_move_records_and_back() {
        if !std::arch::is_x86_feature_detected!("avx512f") {
            eprintln!("skipped: this CPU has no AVX-512F");
            return;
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
