/* CHOLMOD (Debian's libsuitesparse) on a system written by `rca process --export-matrix`:
 * median seconds of analyse (AMD, CHOLMOD's default choice of supernodal or simplicial),
 * numeric factorisation and one solve over RUNS runs, and R = 1 / (sum(b) - b'x).
 *
 *   cc -O2 -o cholmod_time cholmod_time.c -I/usr/include/suitesparse -lcholmod
 *   ./cholmod_time STEP_CATHODE-ANODE.mtx STEP_CATHODE-ANODE_rhs.mtx [RUNS] [simplicial]
 *
 * One thread: run with OMP_NUM_THREADS=1 (and OPENBLAS_NUM_THREADS=1) for numbers comparable
 * with rca's sequential factorisation (benches/factor.sh does).
 */
#include <cholmod.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n) {
    qsort(v, n, sizeof *v, cmp);
    return v[n / 2];
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s MATRIX.mtx RHS.mtx [RUNS] [simplicial]\n", argv[0]);
        return 2;
    }
    int runs = argc > 3 ? atoi(argv[3]) : 7;
    int simplicial = argc > 4 && strcmp(argv[4], "simplicial") == 0;
    cholmod_common c;
    cholmod_start(&c);
    if (simplicial) c.supernodal = CHOLMOD_SIMPLICIAL;
    /* AMD only (CHOLMOD's default also tries METIS when it is compiled in and AMD fills in
     * a lot; rca and faer use AMD). */
    c.nmethods = 1;
    c.method[0].ordering = CHOLMOD_AMD;
    c.postorder = 1;
    FILE *f = fopen(argv[1], "r");
    FILE *g = fopen(argv[2], "r");
    if (!f || !g) {
        fprintf(stderr, "cannot open %s or %s\n", argv[1], argv[2]);
        return 2;
    }
    cholmod_sparse *A = cholmod_read_sparse(f, &c);
    cholmod_dense *B = cholmod_read_dense(g, &c);
    fclose(f);
    fclose(g);
    if (!A || !B) {
        fprintf(stderr, "cannot read the matrix or the right-hand side\n");
        return 2;
    }
    double *ta = malloc(runs * sizeof(double)), *tf = malloc(runs * sizeof(double)),
           *ts = malloc(runs * sizeof(double));
    double r = 0;
    int super = 0;
    long nnz_l = 0;
    for (int k = 0; k < runs; k++) {
        double t0 = now();
        cholmod_factor *L = cholmod_analyze(A, &c);
        double t1 = now();
        cholmod_factorize(A, L, &c);
        double t2 = now();
        cholmod_dense *X = cholmod_solve(CHOLMOD_A, L, B, &c);
        double t3 = now();
        if (c.status != CHOLMOD_OK) {
            fprintf(stderr, "CHOLMOD failed: status %d\n", c.status);
            return 1;
        }
        double sb = 0, btx = 0, *b = B->x, *x = X->x;
        for (size_t i = 0; i < A->nrow; i++) {
            sb += b[i];
            btx += b[i] * x[i];
        }
        r = 1.0 / (sb - btx);
        super = L->is_super;
        nnz_l = (long)c.lnz;
        ta[k] = t1 - t0;
        tf[k] = t2 - t1;
        ts[k] = t3 - t2;
        cholmod_free_dense(&X, &c);
        cholmod_free_factor(&L, &c);
    }
    double a = median(ta, runs), fa = median(tf, runs), s = median(ts, runs);
    printf("| CHOLMOD %d.%d.%d (%s), AMD | %.4f | %.4f | %.4f | %.4f | %.16e |\n",
           CHOLMOD_MAIN_VERSION, CHOLMOD_SUB_VERSION, CHOLMOD_SUBSUB_VERSION,
           super ? "supernodal" : "simplicial", a, fa, s, a + fa + s, r);
    fprintf(stderr, "nnz(L) %ld\n", nnz_l);
    cholmod_free_sparse(&A, &c);
    cholmod_free_dense(&B, &c);
    cholmod_finish(&c);
    return 0;
}
