/* network overview: later */
