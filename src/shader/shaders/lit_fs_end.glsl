    gl_FragColor = color;
}
