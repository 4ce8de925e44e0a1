#ifdef DG_BB_PREMULTIPLIED
    color.rgb *= bb_alpha;
#endif
    gl_FragColor = color;
}
