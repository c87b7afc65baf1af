/* Reads `v px py pz nx ny nz s t` and `f a b c` lines on stdin, runs MikkTSpace's
   genTangSpaceDefault, prints `t x y z w` per face corner (see mikktspace_reference.py). */
#include <stdio.h>
#include <stdlib.h>
#include "mikktspace.h"

static float V[100000][8];
static int F[100000][3];
static float T[300000][4];
static int nv = 0, nf = 0;

static int getNumFaces(const SMikkTSpaceContext *c) { (void)c; return nf; }
static int getNumVerticesOfFace(const SMikkTSpaceContext *c, int f) { (void)c; (void)f; return 3; }
static void getPosition(const SMikkTSpaceContext *c, float o[], int f, int k) {
    (void)c; for (int i = 0; i < 3; i++) o[i] = V[F[f][k]][i];
}
static void getNormal(const SMikkTSpaceContext *c, float o[], int f, int k) {
    (void)c; for (int i = 0; i < 3; i++) o[i] = V[F[f][k]][3 + i];
}
static void getTexCoord(const SMikkTSpaceContext *c, float o[], int f, int k) {
    (void)c; o[0] = V[F[f][k]][6]; o[1] = V[F[f][k]][7];
}
static void setTSpaceBasic(const SMikkTSpaceContext *c, const float t[], float s, int f, int k) {
    (void)c; T[3 * f + k][0] = t[0]; T[3 * f + k][1] = t[1]; T[3 * f + k][2] = t[2]; T[3 * f + k][3] = s;
}

int main(void) {
    char kind;
    while (scanf(" %c", &kind) == 1) {
        if (kind == 'v') {
            for (int i = 0; i < 8; i++) if (scanf("%f", &V[nv][i]) != 1) return 1;
            nv++;
        } else if (kind == 'f') {
            if (scanf("%d %d %d", &F[nf][0], &F[nf][1], &F[nf][2]) != 3) return 1;
            nf++;
        } else return 1;
    }
    SMikkTSpaceInterface it = {0};
    it.m_getNumFaces = getNumFaces;
    it.m_getNumVerticesOfFace = getNumVerticesOfFace;
    it.m_getPosition = getPosition;
    it.m_getNormal = getNormal;
    it.m_getTexCoord = getTexCoord;
    it.m_setTSpaceBasic = setTSpaceBasic;
    SMikkTSpaceContext ctx = {&it, NULL};
    if (!genTangSpaceDefault(&ctx)) return 2;
    for (int k = 0; k < 3 * nf; k++) printf("t %.9g %.9g %.9g %.9g\n", T[k][0], T[k][1], T[k][2], T[k][3]);
    return 0;
}
