//! The few dense linear-algebra routines the project needs beyond ndarray's products:
//! orthonormalisation, a symmetric eigen-solver for small matrices, a Cholesky solve,
//! and a randomised PCA built from them; and the inline rounding of the renderer's loops.

use ndarray::{s, Array1, Array2, ArrayView2, Axis};

use crate::util::rng::Rng;

/// Orthonormalises the columns of `a` in place (modified Gram-Schmidt, twice for
/// stability). Columns that become (numerically) zero are left zero.
pub fn orthonormalize_columns(a: &mut Array2<f64>) {
    let k = a.ncols();
    for _pass in 0..2 {
        for j in 0..k {
            for i in 0..j {
                let d = a.column(i).dot(&a.column(j));
                let ci = a.column(i).to_owned();
                a.column_mut(j).scaled_add(-d, &ci);
            }
            let n = a.column(j).dot(&a.column(j)).sqrt();
            if n > 1e-12 {
                a.column_mut(j).mapv_inplace(|v| v / n);
            } else {
                a.column_mut(j).fill(0.0);
            }
        }
    }
}

/// Eigen-decomposition of a small symmetric matrix by cyclic Jacobi rotations.
/// Returns (eigenvalues descending, eigenvectors as columns).
pub fn symmetric_eigen(m: &Array2<f64>) -> (Array1<f64>, Array2<f64>) {
    let n = m.nrows();
    let mut a = m.clone();
    let mut v = Array2::<f64>::eye(n);
    for _sweep in 0..60 {
        let off: f64 = (0..n).flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j))).map(|(i, j)| a[[i, j]] * a[[i, j]]).sum();
        let scale: f64 = (0..n).map(|i| a[[i, i]] * a[[i, i]]).sum::<f64>().max(1e-300);
        if off <= 1e-22 * scale {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[[p, q]];
                if apq.abs() < 1e-300 {
                    continue;
                }
                let theta = (a[[q, q]] - a[[p, p]]) / (2.0 * apq);
                let t = if theta == 0.0 { 1.0 } else { theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt()) };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[[k, p]], a[[k, q]]);
                    a[[k, p]] = c * akp - s * akq;
                    a[[k, q]] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[[p, k]], a[[q, k]]);
                    a[[p, k]] = c * apk - s * aqk;
                    a[[q, k]] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[[k, p]], v[[k, q]]);
                    v[[k, p]] = c * vkp - s * vkq;
                    v[[k, q]] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| a[[j, j]].total_cmp(&a[[i, i]]));
    let vals = Array1::from_iter(order.iter().map(|&i| a[[i, i]]));
    let mut vecs = Array2::<f64>::zeros((n, n));
    for (dst, &src) in order.iter().enumerate() {
        vecs.column_mut(dst).assign(&v.column(src));
    }
    (vals, vecs)
}

/// Solves (A + λI) X = B for symmetric positive definite A (Cholesky).
pub fn cholesky_solve(a: &Array2<f64>, lambda: f64, b: &Array2<f64>) -> Option<Array2<f64>> {
    let n = a.nrows();
    let mut l = Array2::<f64>::zeros((n, n));
    for i in 0..n {
        for j in 0..=i {
            let mut sum = a[[i, j]] + if i == j { lambda } else { 0.0 };
            for k in 0..j {
                sum -= l[[i, k]] * l[[j, k]];
            }
            if i == j {
                if sum <= 0.0 {
                    return None;
                }
                l[[i, i]] = sum.sqrt();
            } else {
                l[[i, j]] = sum / l[[j, j]];
            }
        }
    }
    let mut x = b.clone();
    for col in 0..b.ncols() {
        // forward: L y = b; back: Lᵀ x = y
        for i in 0..n {
            let mut s = x[[i, col]];
            for k in 0..i {
                s -= l[[i, k]] * x[[k, col]];
            }
            x[[i, col]] = s / l[[i, i]];
        }
        for i in (0..n).rev() {
            let mut s = x[[i, col]];
            for k in i + 1..n {
                s -= l[[k, i]] * x[[k, col]];
            }
            x[[i, col]] = s / l[[i, i]];
        }
    }
    Some(x)
}

/// Top-`k` principal directions of the centred rows of `x` (randomised subspace
/// iteration with oversampling). Returns (components as columns, d x k; standard
/// deviation of the data along each).
pub fn pca(x: ArrayView2<f32>, k: usize, seed: u64) -> (Array2<f32>, Array1<f32>) {
    let (n, d) = x.dim();
    let k = k.min(d).min(n.max(1));
    let p = (k + 16).min(d);
    let xd = x.mapv(|v| v as f64);
    let mut rng = Rng::new(seed);
    let mut q = Array2::<f64>::from_shape_fn((d, p), |_| rng.normal() as f64);
    orthonormalize_columns(&mut q);
    for _ in 0..4 {
        let y = xd.dot(&q); // n x p
        let mut z = xd.t().dot(&y); // d x p
        orthonormalize_columns(&mut z);
        q = z;
    }
    // Rayleigh-Ritz in the subspace: C = Qᵀ XᵀX Q / n
    let xq = xd.dot(&q);
    let c = xq.t().dot(&xq) / n.max(1) as f64;
    let (vals, vecs) = symmetric_eigen(&c);
    let comps = q.dot(&vecs.slice(s![.., ..k]));
    let std = vals.slice(s![..k]).mapv(|v| v.max(0.0).sqrt() as f32);
    (comps.mapv(|v| v as f32), std)
}

/// Column means of `x`.
pub fn column_means(x: ArrayView2<f32>) -> Array1<f32> {
    x.mean_axis(Axis(0)).unwrap_or_else(|| Array1::zeros(x.ncols()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigen_reconstructs_a_symmetric_matrix() {
        let m = ndarray::arr2(&[[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 1.0]]);
        let (vals, vecs) = symmetric_eigen(&m);
        assert!(vals[0] >= vals[1] && vals[1] >= vals[2]);
        let back = vecs.dot(&Array2::from_diag(&vals)).dot(&vecs.t());
        assert!((&back - &m).iter().all(|v| v.abs() < 1e-9));
    }

    #[test]
    fn cholesky_solves() {
        let a = ndarray::arr2(&[[4.0, 1.0], [1.0, 3.0]]);
        let b = ndarray::arr2(&[[1.0], [2.0]]);
        let x = cholesky_solve(&a, 0.0, &b).unwrap();
        let r = a.dot(&x) - &b;
        assert!(r.iter().all(|v| v.abs() < 1e-12));
        assert!(cholesky_solve(&ndarray::arr2(&[[-1.0]]), 0.0, &ndarray::arr2(&[[1.0]])).is_none());
    }

    #[test]
    fn pca_finds_the_dominant_directions() {
        // data spread along two known directions plus a little noise
        let mut rng = Rng::new(3);
        let d = 30;
        let mut u = Array2::<f64>::from_shape_fn((d, 2), |_| rng.normal() as f64);
        orthonormalize_columns(&mut u);
        let x = Array2::<f32>::from_shape_fn((500, d), |(i, j)| {
            let a = ((i * 7919) % 101) as f64 / 101.0 - 0.5;
            let b = ((i * 104729) % 97) as f64 / 97.0 - 0.5;
            (5.0 * a * u[[j, 0]] + 2.0 * b * u[[j, 1]]) as f32 + 0.001 * ((i + j) % 3) as f32
        });
        let mean = column_means(x.view());
        let xc = &x - &mean;
        let (c, std) = pca(xc.view(), 2, 1);
        assert!(std[0] > std[1] * 2.0);
        // the found plane contains the true directions
        for t in 0..2 {
            let col = u.column(t).mapv(|v| v as f32);
            let proj = c.t().dot(&col);
            assert!(proj.dot(&proj) > 0.99, "direction {t} captured {:.3}", proj.dot(&proj));
        }
    }
}

/// `x.floor()` for |x| < 2^31, inline: baseline x86-64 has no rounding instruction, so
/// `f32::floor` is a call into libm, and the rasteriser and texture sampler make millions.
#[inline]
pub fn floor_small(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t > x { t - 1.0 } else { t }
}

/// `x.ceil()` for |x| < 2^31, inline (see [`floor_small`]).
#[inline]
pub fn ceil_small(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t < x { t + 1.0 } else { t }
}
